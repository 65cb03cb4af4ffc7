// ViSP's example/direct-visual-servoing/photometricMappingVisualServoing.cpp (lagadic/visp
// efb30f05) without the display or vpImageIo (the texture is read here), built against ViSP's
// current source (benches/visp/build_visp_current.sh) by benches/visp/mapping.py, reporting
// the pose error at every pass.
//
// The example's set-up: Klimt.pgm on a 0.6 m x 0.42 m plane (vpImageSimulator, bilinear,
// black background), a 320x240 camera, px = py = 870, (160, 120); cdMo = (0, 0, 0.8);
// cMo.buildFrom(0, 0, 1.0, 15°, -5°, 5°) (θu); vpFeatureLuminance with Z = 0.8, border 10,
// wrapped in vpFeatureLuminanceMapping with vpLuminanceDCT(32) or a vpLuminancePCA of 32
// components learnt from views drawn by vpUniRand(17) around the desired pose;
// v = -λ (μ diag(H) + H)⁻¹ Lᵀ e, H = LᵀL, L at the current image, λ = 5, μ = 0.01 for passes
// 1-49 and 1e-4 from pass 50; vpSimulatorCamera (0.04 s, 1 m/s, 90°/s); the loop runs while
// ‖e‖² > 200 and iter < 400 (at most 399 passes).
//
// usage: mapping_servo TEXTURE dct|pca [--views N] [--passes N] [--run-through]
//                      [--basis FILE --mean FILE] [--trace FILE] [--save-views DIR]
//   --views N        PCA: the learning views (the example's 2000)
//   --basis/--mean   PCA: a given basis (32 x d) and mean (d), raw float64, instead of learning
//   --save-views DIR PCA: also write the learning views as DIR/view-NNNN.pgm
//   --run-through    do not stop at ‖e‖² <= 200
//   --trace FILE     CSV: pass, ‖e‖², translation error (m), rotation error (deg), v (6)
// Prints a JSON summary on stdout.
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpMath.h>
#include <visp3/core/vpUniRand.h>
#include <visp3/robot/vpImageSimulator.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureLuminance.h>
#include <visp3/visual_features/vpFeatureLuminanceMapping.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#ifdef ENABLE_VISP_NAMESPACE
using namespace VISP_NAMESPACE_NAME;
#endif

// The next header field of a PGM, skipping whitespace and '#' comments.
static unsigned field(std::ifstream &f)
{
  for (;;) {
    int c = f.peek();
    if (c == '#')
      f.ignore(1 << 20, '\n');
    else if (std::isspace(c))
      f.get();
    else
      break;
  }
  unsigned v = 0;
  f >> v;
  return v;
}

static vpImage<unsigned char> read_pgm(const std::string &path)
{
  std::ifstream f(path, std::ios::binary);
  std::string magic;
  f >> magic;
  unsigned w = field(f), h = field(f), maxval = field(f);
  f.get();
  if (!f || magic != "P5" || maxval != 255) {
    std::cerr << path << ": not an 8-bit binary PGM" << std::endl;
    std::exit(2);
  }
  vpImage<unsigned char> I(h, w);
  f.read(reinterpret_cast<char *>(I.bitmap), static_cast<std::streamsize>(w) * h);
  return I;
}

static void write_pgm(const std::string &path, const vpImage<unsigned char> &I)
{
  std::ofstream f(path, std::ios::binary);
  f << "P5\n" << I.getWidth() << " " << I.getHeight() << "\n255\n";
  f.write(reinterpret_cast<const char *>(I.bitmap), static_cast<std::streamsize>(I.getSize()));
}

static std::vector<double> read_doubles(const std::string &path)
{
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  std::streamsize n = f.tellg();
  std::vector<double> v(static_cast<size_t>(n) / sizeof(double));
  f.seekg(0);
  f.read(reinterpret_cast<char *>(v.data()), n);
  return v;
}

// Translation (m) and rotation (deg) of cdMc = cdMo cMo⁻¹.
static void pose_error(const vpHomogeneousMatrix &cMo, const vpHomogeneousMatrix &cdMo, double &t, double &r)
{
  vpHomogeneousMatrix d = cdMo * cMo.inverse();
  t = std::sqrt(d[0][3] * d[0][3] + d[1][3] * d[1][3] + d[2][3] * d[2][3]);
  double s = 0.5 * std::sqrt(std::pow(d[2][1] - d[1][2], 2) + std::pow(d[0][2] - d[2][0], 2) +
                             std::pow(d[1][0] - d[0][1], 2));
  double c = 0.5 * (d[0][0] + d[1][1] + d[2][2] - 1.0);
  r = vpMath::deg(std::atan2(s, c));
}

int main(int argc, char **argv)
{
  if (argc < 3) {
    std::cerr << "usage: " << argv[0] << " TEXTURE dct|pca [options]" << std::endl;
    return 2;
  }
  std::string texture = argv[1], method = argv[2], trace, basis_file, mean_file, save_views;
  unsigned views = 2000, k = 32;
  int niter = 400;
  bool run_through = false;
  for (int a = 3; a < argc; ++a) {
    std::string o = argv[a];
    if (o == "--views") views = static_cast<unsigned>(std::stoi(argv[++a]));
    else if (o == "--passes") niter = std::stoi(argv[++a]) + 1;
    else if (o == "--run-through") run_through = true;
    else if (o == "--trace") trace = argv[++a];
    else if (o == "--basis") basis_file = argv[++a];
    else if (o == "--mean") mean_file = argv[++a];
    else if (o == "--save-views") save_views = argv[++a];
    else { std::cerr << "unknown option " << o << std::endl; return 2; }
  }
  double opt_lambda = 5.0, mu = 0.01, lambdaGN = opt_lambda;
  const double Z = 0.8, scenew = 0.6, sceneh = 0.42;
  vpImage<unsigned char> Itexture = read_pgm(texture);
  vpColVector X[4];
  const double corners[4][2] = { {-1, -1}, {1, -1}, {1, 1}, {-1, 1} };
  for (int i = 0; i < 4; i++) {
    X[i].resize(3);
    X[i][0] = corners[i][0] * scenew / 2.0;
    X[i][1] = corners[i][1] * sceneh / 2.0;
    X[i][2] = 0;
  }
  vpImageSimulator sim;
  sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  sim.setCleanPreviousImage(true, vpColor::black);
  sim.init(Itexture, X);
  vpImage<unsigned char> I(240, 320, 0), Id;
  vpHomogeneousMatrix cdMo;
  cdMo[2][3] = Z;
  vpCameraParameters cam(870, 870, 160, 120);
  std::shared_ptr<vpLuminanceMapping> sMapping, sdMapping;
  double learn_s = 0.0, explained = 0.0;
  if (method == "pca") {
    vpLuminancePCA pca;
    if (!basis_file.empty()) {
      std::vector<double> b = read_doubles(basis_file), m = read_doubles(mean_file);
      auto basis = std::make_shared<vpMatrix>(k, static_cast<unsigned>(m.size()));
      auto mean = std::make_shared<vpColVector>(static_cast<unsigned>(m.size()));
      std::copy(b.begin(), b.end(), basis->data);
      std::copy(m.begin(), m.end(), mean->data);
      pca = vpLuminancePCA(basis, mean, vpColVector(k, 0.0));
    }
    else {
      vpUniRand random(17);  // the example's draws, in its order
      std::vector<vpImage<unsigned char>> images(views);
      for (unsigned i = 0; i < views; ++i) {
        vpColVector to(3, 0.0), positionNoise(3, 0.0);
        positionNoise[0] = random.uniform(-scenew / 16.0, scenew / 16.0);
        positionNoise[1] = random.uniform(-sceneh / 16.0, sceneh / 16.0);
        positionNoise[2] = random.uniform(0.0, Z / 16.0);
        to[0] = random.uniform(-scenew / 16.0, scenew / 16.0);
        to[1] = random.uniform(-sceneh / 16.0, sceneh / 16.0);
        const vpColVector from = vpColVector(cdMo.getTranslationVector()) + positionNoise;
        vpRotationMatrix Rrot(0.0, 0.0, vpMath::rad(random.uniform(-10, 10)));
        vpHomogeneousMatrix dbMo = vpMath::lookAt(from, to, Rrot * vpColVector({ 0.0, 1.0, 0.0 }));
        sim.setCameraPosition(dbMo);
        sim.getImage(I, cam);
        images[i] = I;
        if (!save_views.empty()) {
          char name[64];
          std::snprintf(name, sizeof name, "/view-%04u.pgm", i);
          write_pgm(save_views + name, I);
        }
      }
      auto t0 = std::chrono::steady_clock::now();
      pca = vpLuminancePCA::learn(images, k, vpFeatureLuminance::DEFAULT_BORDER);
      learn_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      explained = pca.getExplainedVariance().sum();
    }
    sMapping = std::make_shared<vpLuminancePCA>(pca);
    sdMapping = std::make_shared<vpLuminancePCA>(pca);
  }
  else {
    sMapping = std::make_shared<vpLuminanceDCT>(k);
    sdMapping = std::make_shared<vpLuminanceDCT>(k);
  }
  sim.setCameraPosition(cdMo);
  sim.getImage(I, cam);
  Id = I;
  vpHomogeneousMatrix cMo;
  cMo.buildFrom(0.0, 0, Z + 0.2, vpMath::rad(15), vpMath::rad(-5), vpMath::rad(5));
  vpHomogeneousMatrix wMo, wMc;
  sim.setCameraPosition(cMo);
  I = 0u;
  sim.getImage(I, cam);
  vpSimulatorCamera robot;
  robot.setSamplingTime(0.04);
  wMc = wMo * cMo.inverse();
  robot.setPosition(wMc);
  vpFeatureLuminance luminanceI;
  luminanceI.init(I.getHeight(), I.getWidth(), Z);
  luminanceI.setCameraParameters(cam);
  vpFeatureLuminanceMapping sI(luminanceI, sMapping);
  sI.buildFrom(I);
  vpFeatureLuminance luminanceId;
  luminanceId.init(I.getHeight(), I.getWidth(), Z);
  luminanceId.setCameraParameters(cam);
  vpFeatureLuminanceMapping sId(luminanceId, sdMapping);
  sId.buildFrom(Id);
  robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);

  int iter = 1, iterGN = 400 / 8, passes = 0, stop_pass = 0;
  double normError = 0, t0e, r0e, stop_t = -1, stop_r = -1;
  pose_error(cMo, cdMo, t0e, r0e);
  vpColVector v, error(sI.dimension_s(), 0);
  vpMatrix L, Hs(6, 6), H, diagHs(6, 6);
  std::ofstream tr;
  if (!trace.empty()) tr.open(trace);
  auto start = std::chrono::steady_clock::now();
  do {
    iter++;
    sim.setCameraPosition(cMo);
    sim.getImage(I, cam);
    sI.buildFrom(I);
    if (iter > iterGN) {
      mu = 0.0001;
      opt_lambda = lambdaGN;
    }
    sI.interaction(L);
    sI.error(sId, error);
    Hs = L.AtA();
    for (unsigned i = 0; i < 6; i++) diagHs[i][i] = Hs[i][i];
    H = ((mu * diagHs) + Hs).inverseByLU();
    v = -opt_lambda * H * L.t() * error;
    normError = error.sumSquare();
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
    wMc = robot.getPosition();
    cMo = wMc.inverse() * wMo;
    ++passes;
    double te, re;
    pose_error(cMo, cdMo, te, re);
    if (stop_pass == 0 && normError <= 200) { stop_pass = passes; stop_t = te; stop_r = re; }
    if (tr.is_open()) {
      tr.precision(10);
      tr << passes << "," << normError << "," << te << "," << re;
      for (unsigned i = 0; i < 6; ++i) tr << "," << v[i];
      tr << "\n";
    }
  } while ((run_through || normError > 200) && iter < niter);
  double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double te, re;
  pose_error(cMo, cdMo, te, re);
  std::printf("{\"method\": \"%s\", \"views\": %u, \"learn_s\": %.3f, \"explained_sigma_sum\": %.6f,\n"
              " \"start\": {\"t_m\": %.6g, \"r_deg\": %.6g}, \"passes\": %d, \"final_norm_error_sq\": %.6g,\n"
              " \"stop_pass\": %d, \"stop_t_m\": %.6g, \"stop_r_deg\": %.6g,\n"
              " \"final_t_m\": %.6g, \"final_r_deg\": %.6g, \"ms_per_pass\": %.4f}\n",
              method.c_str(), method == "pca" ? views : 0u, learn_s, explained, t0e, r0e, passes, normError,
              stop_pass, stop_t, stop_r, te, re, 1e3 * total / passes);
  return 0;
}
