// ViSP's side of the peer benchmark (benches/visp/peer.py builds and drives it).
//
// Reads a job file of one command a line, runs each command with ViSP 3.5 and prints one
// JSON object on stdout, one member a command. Images are 8-bit PGM; large results (L_I,
// rendered images) go to files next to the job. Each operation is timed with
// std::chrono::steady_clock over `reps` repetitions (median and minimum, microseconds).
//
// Commands (numbers in ViSP's conventions: x right, y down, z forward, x = (u - u0)/px):
//   camera W H px py u0 v0
//   reps N
//   moments IMAGE ORDER                 vpMomentObject(ORDER).fromImage(I, cam, BLACK)
//   basic IMAGE ORDER A B C             vpFeatureMomentBasic on a vpMomentObject(ORDER + 1):
//                                       L of every m_pq with p + q <= ORDER, plane 1/Z = Ax + By + C
//   xn IMAGE DESIRED ZSTAR A B C        vpMomentCommon / vpFeatureMomentCommon: x_n, y_n, a_n and
//                                       L[x_n], L[y_n], L[a_n] (a* = m00 of DESIRED, Z* = ZSTAR)
//   luminance IMAGE Z OUT               vpFeatureLuminance (border 10, depth Z): L_I to OUT
//                                       (float64, N x 6, row-major)
//   render TEXTURE OUT MODE X0 Y0 X1 Y1 X2 Y2 X3 Y3 M00 M01 M02 M03 M10 ... M23
//                                       vpImageSimulator (bilinear) of TEXTURE on the quad with
//                                       corners (Xi, Yi, 0) seen from cMo (3 x 4, row-major),
//                                       on a black background, written to OUT (PGM). MODE: color
//                                       (the default constructor's COLORED, as ViSP's photometric
//                                       example uses) or gray (GRAY_SCALED)
//   step CURRENT DESIRED Z LAMBDA       one step of ViSP's photometric servo: sI.buildFrom(I) and
//                                       vpServo::computeControlLaw() (current L, EYEINHAND_CAMERA)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpMomentBasic.h>
#include <visp3/core/vpMomentCommon.h>
#include <visp3/core/vpMomentDatabase.h>
#include <visp3/core/vpMomentObject.h>
#include <visp3/io/vpImageIo.h>
#include <visp3/robot/vpImageSimulator.h>
#include <visp3/visual_features/vpFeatureLuminance.h>
#include <visp3/visual_features/vpFeatureMomentBasic.h>
#include <visp3/visual_features/vpFeatureMomentCommon.h>
#include <visp3/visual_features/vpFeatureMomentDatabase.h>
#include <visp3/vs/vpServo.h>

namespace {

struct Timing {
  double median_us;
  double min_us;
  int reps;
};

// Median and minimum of `reps` timed calls (one untimed call first, to warm caches).
Timing time_it(const std::function<void()> &fn, int reps) {
  fn();
  std::vector<double> t;
  t.reserve(reps);
  for (int i = 0; i < reps; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    fn();
    auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(t.begin(), t.end());
  double med = (reps % 2) ? t[reps / 2] : 0.5 * (t[reps / 2 - 1] + t[reps / 2]);
  return {med, t.front(), reps};
}

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string timing_json(const Timing &t) {
  return "{\"median_us\": " + num(t.median_us) + ", \"min_us\": " + num(t.min_us) +
         ", \"reps\": " + std::to_string(t.reps) + "}";
}

std::string row_json(const vpMatrix &L) {
  std::string s = "[";
  for (unsigned int c = 0; c < L.getCols(); ++c) s += (c ? ", " : "") + num(L[0][c]);
  return s + "]";
}

vpImage<unsigned char> read_pgm(const std::string &path) {
  vpImage<unsigned char> I;
  vpImageIo::read(I, path);
  return I;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " JOBFILE\n";
    return 2;
  }
  std::ifstream job(argv[1]);
  if (!job) {
    std::cerr << "cannot read " << argv[1] << "\n";
    return 2;
  }
  vpCameraParameters cam;
  unsigned int width = 0, height = 0;
  int reps = 50;
  std::vector<std::string> members;

  try {
    std::string line;
    while (std::getline(job, line)) {
      std::istringstream in(line);
      std::string cmd;
      if (!(in >> cmd) || cmd[0] == '#') continue;

      if (cmd == "camera") {
        double px, py, u0, v0;
        in >> width >> height >> px >> py >> u0 >> v0;
        cam.initPersProjWithoutDistortion(px, py, u0, v0);
      } else if (cmd == "reps") {
        in >> reps;
      } else if (cmd == "moments") {
        std::string path;
        unsigned int order;
        in >> path >> order;
        vpImage<unsigned char> I = read_pgm(path);
        vpMomentObject obj(order);
        obj.setType(vpMomentObject::DENSE_FULL_OBJECT);
        Timing t = time_it([&] { obj.fromImage(I, cam, vpMomentObject::BLACK); }, reps);
        std::string m = "[";
        for (unsigned int p = 0; p <= order; ++p) {
          m += p ? ", [" : "[";
          for (unsigned int q = 0; q <= order; ++q) m += (q ? ", " : "") + num(p + q <= order ? obj.get(p, q) : 0.0);
          m += "]";
        }
        members.push_back("\"moments\": {\"m\": " + m + "], \"time\": " + timing_json(t) + "}");
      } else if (cmd == "basic") {
        std::string path;
        unsigned int order;
        double A, B, C;
        in >> path >> order >> A >> B >> C;
        vpImage<unsigned char> I = read_pgm(path);
        vpMomentObject obj(order + 1);  // L[m_pq] reads moments of order p + q + 1
        obj.setType(vpMomentObject::DENSE_FULL_OBJECT);
        obj.fromImage(I, cam, vpMomentObject::BLACK);
        vpMomentDatabase db;
        vpMomentBasic mb;
        mb.linkTo(db);
        db.updateAll(obj);
        mb.compute();
        vpFeatureMomentDatabase fdb;
        vpFeatureMomentBasic fmb(db, A, B, C, &fdb);
        Timing t = time_it([&] { fmb.update(A, B, C); }, reps);
        std::string rows = "[";
        bool first = true;
        for (unsigned int n = 0; n <= order; ++n)
          for (unsigned int p = n + 1; p-- > 0;) {  // photomoments' moment_indices order
            unsigned int q = n - p;
            rows += (first ? "" : ", ") + std::string("{\"p\": ") + std::to_string(p) +
                    ", \"q\": " + std::to_string(q) + ", \"L\": " + row_json(fmb.interaction(p, q)) + "}";
            first = false;
          }
        members.push_back("\"basic\": {\"rows\": " + rows + "], \"time\": " + timing_json(t) + "}");
      } else if (cmd == "xn") {
        std::string path, dpath;
        double zstar, A, B, C;
        in >> path >> dpath >> zstar >> A >> B >> C;
        vpImage<unsigned char> I = read_pgm(path), Id = read_pgm(dpath);
        vpMomentObject obj(6), dst(6);  // vpMomentCommon reads moments to order 5 (+1 for L)
        obj.setType(vpMomentObject::DENSE_FULL_OBJECT);
        dst.setType(vpMomentObject::DENSE_FULL_OBJECT);
        obj.fromImage(I, cam, vpMomentObject::BLACK);
        dst.fromImage(Id, cam, vpMomentObject::BLACK);
        vpMomentCommon mc(vpMomentCommon::getSurface(dst), vpMomentCommon::getMu3(dst), vpMomentCommon::getAlpha(dst),
                          zstar);
        mc.updateAll(obj);
        vpFeatureMomentCommon fmc(mc);
        fmc.updateAll(A, B, C);
        vpFeatureMomentGravityCenterNormalized &g = fmc.getFeatureGravityNormalized();
        vpFeatureMomentAreaNormalized &an = fmc.getFeatureAn();
        members.push_back("\"xn\": {\"s\": [" + num(g.get_s()[0]) + ", " + num(g.get_s()[1]) + ", " +
                          num(an.get_s()[0]) + "], \"L\": [" + row_json(g.interaction(1)) + ", " +
                          row_json(g.interaction(2)) + ", " + row_json(an.interaction(1)) + "]}");
      } else if (cmd == "luminance") {
        std::string path, out;
        double Z;
        in >> path >> Z >> out;
        vpImage<unsigned char> I = read_pgm(path);
        vpFeatureLuminance sI;
        sI.init(I.getHeight(), I.getWidth(), Z);
        sI.setCameraParameters(cam);
        vpMatrix L;
        Timing t = time_it(
            [&] {
              sI.buildFrom(I);
              sI.interaction(L);
            },
            reps);
        std::ofstream f(out, std::ios::binary);
        f.write(reinterpret_cast<const char *>(L.data), sizeof(double) * L.getRows() * L.getCols());
        members.push_back("\"luminance\": {\"rows\": " + std::to_string(L.getRows()) + ", \"time\": " + timing_json(t) +
                          "}");
      } else if (cmd == "render") {
        std::string tpath, out, mode;
        in >> tpath >> out >> mode;
        vpColVector X[4];
        for (auto &x : X) {
          x.resize(3);
          in >> x[0] >> x[1];
          x[2] = 0;
        }
        vpHomogeneousMatrix cMo;
        for (unsigned int r = 0; r < 3; ++r)
          for (unsigned int c = 0; c < 4; ++c) in >> cMo[r][c];
        vpImage<unsigned char> tex = read_pgm(tpath);
        vpImageSimulator sim(mode == "gray" ? vpImageSimulator::GRAY_SCALED : vpImageSimulator::COLORED);
        sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
        sim.init(tex, X);
        vpImage<unsigned char> I(height, width, 0);
        Timing t = time_it(
            [&] {
              sim.setCameraPosition(cMo);
              sim.getImage(I, cam);
            },
            reps);
        vpImageIo::write(I, out);
        members.push_back("\"render_" + mode + "\": {\"time\": " + timing_json(t) + "}");
      } else if (cmd == "step") {
        std::string cpath, dpath;
        double Z, lambda;
        in >> cpath >> dpath >> Z >> lambda;
        vpImage<unsigned char> I = read_pgm(cpath), Id = read_pgm(dpath);
        vpFeatureLuminance sI, sId;
        sI.init(I.getHeight(), I.getWidth(), Z);
        sI.setCameraParameters(cam);
        sI.buildFrom(I);
        sId.init(Id.getHeight(), Id.getWidth(), Z);
        sId.setCameraParameters(cam);
        sId.buildFrom(Id);
        vpServo servo;
        servo.setServo(vpServo::EYEINHAND_CAMERA);
        servo.addFeature(sI, sId);
        servo.setLambda(lambda);
        servo.setInteractionMatrixType(vpServo::CURRENT);
        vpColVector v;
        Timing t = time_it(
            [&] {
              sI.buildFrom(I);
              v = servo.computeControlLaw();
            },
            reps);
        std::string vs = "[";
        for (unsigned int i = 0; i < v.getRows(); ++i) vs += (i ? ", " : "") + num(v[i]);
        members.push_back("\"step\": {\"v\": " + vs + "], \"e2\": " + num(servo.getError().sumSquare()) +
                          ", \"time\": " + timing_json(t) + "}");
        servo.kill();
      } else {
        std::cerr << "unknown command: " << cmd << "\n";
        return 2;
      }
    }
  } catch (const vpException &e) {
    std::cerr << "ViSP exception: " << e.getMessage() << "\n";
    return 1;
  }
  std::cout << "{";
  for (size_t i = 0; i < members.size(); ++i) std::cout << (i ? ",\n " : "") << members[i];
  std::cout << "}\n";
  return 0;
}
