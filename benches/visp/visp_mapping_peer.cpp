// ViSP's luminance mappings (vpLuminanceDCT, vpLuminancePCA through vpFeatureLuminanceMapping,
// ViSP's current source, benches/visp/build_visp_current.sh) on 8-bit PGM images, for
// benches/visp/mapping.py. Reads a job file, one command a line:
//
//   cam PX PY U0 V0            the camera (the image size is the images')
//   depth Z                    vpFeatureLuminance's constant depth
//   dct K IMAGE                s and L of vpLuminanceDCT(K) at IMAGE
//   pca_learn K LIST IMAGE     vpLuminancePCA::learn from the PGM files named in LIST (one a
//                              line), border 10; its basis and mean to OUT/visp_basis.bin and
//                              OUT/visp_mean.bin (float64, row-major); s and L at IMAGE
//   pca_given BASIS MEAN K IMAGE   the same with a given basis (K x d) and mean (d), raw float64
//
// and prints one JSON object: for each command, s, L (rows), the seconds it took.
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpImage.h>
#include <visp3/visual_features/vpFeatureLuminance.h>
#include <visp3/visual_features/vpFeatureLuminanceMapping.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef ENABLE_VISP_NAMESPACE
using namespace VISP_NAMESPACE_NAME;
#endif

static vpImage<unsigned char> read_pgm(const std::string &path)
{
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw std::runtime_error("cannot read " + path);
  std::string magic;
  unsigned w = 0, h = 0, maxval = 0;
  f >> magic >> w >> h >> maxval;
  f.get();
  if (magic != "P5" || maxval != 255)
    throw std::runtime_error(path + ": not an 8-bit binary PGM");
  vpImage<unsigned char> I(h, w);
  f.read(reinterpret_cast<char *>(I.bitmap), static_cast<std::streamsize>(w) * h);
  return I;
}

static std::vector<double> read_doubles(const std::string &path)
{
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f)
    throw std::runtime_error("cannot read " + path);
  std::streamsize n = f.tellg();
  std::vector<double> v(static_cast<size_t>(n) / sizeof(double));
  f.seekg(0);
  f.read(reinterpret_cast<char *>(v.data()), n);
  return v;
}

static void write_doubles(const std::string &path, const double *data, size_t n)
{
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(n * sizeof(double)));
}

static std::string json_vector(const vpColVector &v)
{
  std::ostringstream o;
  o.precision(17);
  o << "[";
  for (unsigned i = 0; i < v.size(); ++i)
    o << (i ? "," : "") << v[i];
  o << "]";
  return o.str();
}

static std::string json_matrix(const vpMatrix &M)
{
  std::ostringstream o;
  o.precision(17);
  o << "[";
  for (unsigned i = 0; i < M.getRows(); ++i) {
    o << (i ? "," : "") << "[";
    for (unsigned j = 0; j < M.getCols(); ++j)
      o << (j ? "," : "") << M[i][j];
    o << "]";
  }
  o << "]";
  return o.str();
}

struct Context
{
  vpCameraParameters cam;
  double Z = 1.0;
};

// s and L of a mapping at an image, as ViSP's example computes them: vpFeatureLuminance
// (border 10, constant Z) wrapped by vpFeatureLuminanceMapping, buildFrom then interaction.
static std::string measure(const Context &c, std::shared_ptr<vpLuminanceMapping> mapping, vpImage<unsigned char> &I,
                           double seconds)
{
  vpFeatureLuminance lum;
  lum.init(I.getHeight(), I.getWidth(), c.Z);
  lum.setCameraParameters(c.cam);
  vpFeatureLuminanceMapping f(lum, mapping);
  auto t0 = std::chrono::steady_clock::now();
  f.buildFrom(I);
  vpMatrix L;
  f.interaction(L);
  double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream o;
  o.precision(17);
  o << "{\"s\":" << json_vector(f.get_s()) << ",\"L\":" << json_matrix(L) << ",\"border\":" << lum.getBorder()
    << ",\"seconds_measure\":" << t << ",\"seconds_learn\":" << seconds << "}";
  return o.str();
}

int main(int argc, char **argv)
{
  if (argc != 3) {
    std::cerr << "usage: " << argv[0] << " JOB OUT_DIR" << std::endl;
    return 2;
  }
  try {
    std::ifstream job(argv[1]);
    std::string out = argv[2], line;
    Context c;
    std::vector<std::string> parts;
    while (std::getline(job, line)) {
      std::istringstream in(line);
      std::string cmd;
      if (!(in >> cmd))
        continue;
      if (cmd == "cam") {
        double px, py, u0, v0;
        in >> px >> py >> u0 >> v0;
        c.cam.initPersProjWithoutDistortion(px, py, u0, v0);
      }
      else if (cmd == "depth") {
        in >> c.Z;
      }
      else if (cmd == "dct") {
        unsigned k;
        std::string image;
        in >> k >> image;
        vpImage<unsigned char> I = read_pgm(image);
        parts.push_back("\"dct\":" + measure(c, std::make_shared<vpLuminanceDCT>(k), I, 0.0));
      }
      else if (cmd == "pca_learn") {
        unsigned k;
        std::string list, image, name;
        in >> k >> list >> image;
        std::ifstream names(list);
        std::vector<vpImage<unsigned char>> views;
        while (names >> name)
          views.push_back(read_pgm(name));
        auto t0 = std::chrono::steady_clock::now();
        vpLuminancePCA pca = vpLuminancePCA::learn(views, k, vpFeatureLuminance::DEFAULT_BORDER);
        double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::shared_ptr<vpMatrix> basis = pca.getBasis();
        std::shared_ptr<vpColVector> mean = pca.getMean();
        write_doubles(out + "/visp_basis.bin", basis->data, basis->size());
        write_doubles(out + "/visp_mean.bin", mean->data, mean->size());
        vpImage<unsigned char> I = read_pgm(image);
        std::string m = measure(c, std::make_shared<vpLuminancePCA>(pca), I, t);
        m.pop_back();
        parts.push_back("\"pca_learn\":" + m + ",\"explained\":" + json_vector(pca.getExplainedVariance()) + "}");
      }
      else if (cmd == "pca_given") {
        std::string basis_file, mean_file, image;
        unsigned k;
        in >> basis_file >> mean_file >> k >> image;
        std::vector<double> b = read_doubles(basis_file), m = read_doubles(mean_file);
        auto basis = std::make_shared<vpMatrix>(k, static_cast<unsigned>(m.size()));
        auto mean = std::make_shared<vpColVector>(static_cast<unsigned>(m.size()));
        if (b.size() != basis->size())
          throw std::runtime_error("the basis does not hold K x d values");
        std::copy(b.begin(), b.end(), basis->data);
        std::copy(m.begin(), m.end(), mean->data);
        auto pca = std::make_shared<vpLuminancePCA>(basis, mean, vpColVector(k, 0.0));
        vpImage<unsigned char> I = read_pgm(image);
        parts.push_back("\"pca_given\":" + measure(c, pca, I, 0.0));
      }
      else {
        throw std::runtime_error("unknown command: " + cmd);
      }
    }
    std::cout << "{";
    for (size_t i = 0; i < parts.size(); ++i)
      std::cout << (i ? ",\n" : "") << parts[i];
    std::cout << "}" << std::endl;
  }
  catch (const std::exception &e) {
    std::cerr << "error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
