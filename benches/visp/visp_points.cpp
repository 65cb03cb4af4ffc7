// ViSP's side of the point-set comparison (benches/visp/points_peer.py builds and drives it).
//
// Reads a job file and prints one JSON object: the moments of a point set as a DISCRETE
// vpMomentObject, and ViSP's interaction matrices of its moment features. Job lines:
//   plane A B C          the plane of the points, 1/Z = A x + B y + C
//   zstar Z              the desired depth of vpMomentCommon
//   current x0 y0 x1 y1 ...   the points measured (normalized coordinates)
//   desired x0 y0 ...         the desired points (a* = mu20* + mu02*, the alpha and mu3 references)
// Output members: "m" (m_pq, p + q <= 6, as m[p][q]), "basic" (L[m_pq], p + q <= 3, from
// vpFeatureMomentBasic), "centered" (L[mu_pq], p + q <= 3, vpFeatureMomentCentered), and
// "xg", "yg", "xn", "yn", "an", "area", "alpha": {"s": value, "L": row} from
// vpFeatureMomentCommon.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <visp3/core/vpMomentCommon.h>
#include <visp3/core/vpMomentObject.h>
#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeatureMomentCommon.h>

namespace {

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string row_json(const vpMatrix &L) {
  std::string s = "[";
  for (unsigned int c = 0; c < L.getCols(); ++c) s += (c ? ", " : "") + num(L[0][c]);
  return s + "]";
}

std::string feature_json(const std::string &name, double s, const vpMatrix &L) {
  return "\"" + name + "\": {\"s\": " + num(s) + ", \"L\": " + row_json(L) + "}";
}

// photomoments' moment_indices(order): by total order, then p descending.
template <class F>
std::string rows_json(unsigned int order, F interaction) {
  std::string rows = "[";
  bool first = true;
  for (unsigned int n = 0; n <= order; ++n)
    for (unsigned int p = n + 1; p-- > 0;) {
      unsigned int q = n - p;
      rows += (first ? "" : ", ") + std::string("{\"p\": ") + std::to_string(p) + ", \"q\": " + std::to_string(q) +
              ", \"L\": " + row_json(interaction(p, q)) + "}";
      first = false;
    }
  return rows + "]";
}

std::vector<vpPoint> read_points(std::istringstream &in) {
  std::vector<vpPoint> pts;
  double x, y;
  while (in >> x >> y) {
    vpPoint p;
    p.set_x(x);
    p.set_y(y);
    pts.push_back(p);
  }
  return pts;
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
  double A = 0, B = 0, C = 1, zstar = 1;
  std::vector<vpPoint> current, desired;
  std::string line;
  while (std::getline(job, line)) {
    std::istringstream in(line);
    std::string cmd;
    if (!(in >> cmd) || cmd[0] == '#') continue;
    if (cmd == "plane") {
      in >> A >> B >> C;
    } else if (cmd == "zstar") {
      in >> zstar;
    } else if (cmd == "current") {
      current = read_points(in);
    } else if (cmd == "desired") {
      desired = read_points(in);
    } else {
      std::cerr << "unknown command: " << cmd << "\n";
      return 2;
    }
  }
  try {
    // vpMomentCommon reads moments to order 5, its interaction matrices one more.
    vpMomentObject obj(6), dst(6);
    obj.setType(vpMomentObject::DISCRETE);
    dst.setType(vpMomentObject::DISCRETE);
    obj.fromVector(current);
    dst.fromVector(desired);
    vpMomentCommon mc(vpMomentCommon::getSurface(dst), vpMomentCommon::getMu3(dst), vpMomentCommon::getAlpha(dst),
                      zstar);
    mc.updateAll(obj);
    vpFeatureMomentCommon fmc(mc);
    fmc.updateAll(A, B, C);

    std::string m = "[";
    for (unsigned int p = 0; p <= 6; ++p) {
      m += p ? ", [" : "[";
      for (unsigned int q = 0; q <= 6; ++q) m += (q ? ", " : "") + num(p + q <= 6 ? obj.get(p, q) : 0.0);
      m += "]";
    }
    vpFeatureMomentBasic &basic = fmc.getFeatureMomentBasic();
    vpFeatureMomentCentered &centered = fmc.getFeatureCentered();
    vpFeatureMomentGravityCenter &g = fmc.getFeatureGravityCenter();
    vpFeatureMomentGravityCenterNormalized &gn = fmc.getFeatureGravityNormalized();
    vpFeatureMomentAreaNormalized &an = fmc.getFeatureAn();
    vpFeatureMomentArea &area = fmc.getFeatureArea();
    vpFeatureMomentAlpha &alpha = fmc.getFeatureAlpha();
    std::cout << "{\"m\": " << m << "],\n \"basic\": "
              << rows_json(3, [&](unsigned int p, unsigned int q) { return basic.interaction(p, q); })
              << ",\n \"centered\": "
              << rows_json(3, [&](unsigned int p, unsigned int q) { return centered.interaction(p, q); }) << ",\n "
              << feature_json("xg", g.get_s()[0], g.interaction(1)) << ",\n "
              << feature_json("yg", g.get_s()[1], g.interaction(2)) << ",\n "
              << feature_json("xn", gn.get_s()[0], gn.interaction(1)) << ",\n "
              << feature_json("yn", gn.get_s()[1], gn.interaction(2)) << ",\n "
              << feature_json("an", an.get_s()[0], an.interaction(1)) << ",\n "
              << feature_json("area", area.get_s()[0], area.interaction(1)) << ",\n "
              << feature_json("alpha", alpha.get_s()[0], alpha.interaction(1)) << "}\n";
  } catch (const vpException &e) {
    std::cerr << "ViSP exception: " << e.getMessage() << "\n";
    return 1;
  }
  return 0;
}
