// A minimal equivalent of ViSP 3.5's example/direct-visual-servoing/photometricVisualServoing.cpp
// (Debian's libvisp-dev ships no examples), without the display, that also reports the pose
// error and the time of each iteration. benches/visp/peer.py builds and runs it
// (`python benches/visp/peer.py servo`).
//
// The set-up is the example's: the texture (Klimt.pgm of visp-images-data) mapped onto a
// 0.6 m x 0.43 m plane by vpImageSimulator (bilinear); a 320x240 camera, px = py = 870,
// (u0, v0) = (160, 120); desired pose 1 m in front (cdMo = translation (0, 0, 1)); start
// cMo.buildFrom(0, 0, 1.2, 15°, -5°, 20°) (θu); vpFeatureLuminance with Z = 1; vpServo
// EYEINHAND_CAMERA, current L, λ = 30; vpSimulatorCamera with a 0.04 s sampling time and its
// default velocity limits (0.2 m/s, 0.7 rad/s). The example's loop runs while
// ‖e‖² > 10000 and iter < 400, where iter counts from 1 and is incremented before each step:
// at most 399 steps.
//
// usage: photometric_servo TEXTURE [STEPS] [--run-through] [--trace FILE]
//   STEPS          steps to run at most (default 400)
//   --run-through  do not stop at the example's stop test (‖e‖² <= 10000); run STEPS steps
//   --trace FILE   write one CSV line per step: step, ‖e‖², |v|, translation error (m),
//                  rotation error (deg), step time (µs)
// Prints a JSON summary on stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageTools.h>
#include <visp3/core/vpMath.h>
#include <visp3/io/vpImageIo.h>
#include <visp3/robot/vpImageSimulator.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureLuminance.h>
#include <visp3/vs/vpServo.h>

namespace {

using Clock = std::chrono::steady_clock;

double us(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }

// Translation (m) and rotation (deg, from atan2 of the sine and cosine) of cdMc = cdMo cMo^-1.
void pose_error(const vpHomogeneousMatrix &cMo, const vpHomogeneousMatrix &cdMo, double &t, double &r) {
  vpHomogeneousMatrix d = cdMo * cMo.inverse();
  t = std::sqrt(d[0][3] * d[0][3] + d[1][3] * d[1][3] + d[2][3] * d[2][3]);
  double s = 0.5 * std::sqrt(std::pow(d[2][1] - d[1][2], 2) + std::pow(d[0][2] - d[2][0], 2) +
                             std::pow(d[1][0] - d[0][1], 2));
  double c = 0.5 * (d[0][0] + d[1][1] + d[2][2] - 1.0);
  r = vpMath::deg(std::atan2(s, c));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double> &v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " TEXTURE [STEPS] [--run-through] [--trace FILE]\n";
    return 2;
  }
  std::string texture = argv[1];
  int steps = 400;
  bool run_through = false;
  std::string trace_path;
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--run-through"))
      run_through = true;
    else if (!std::strcmp(argv[i], "--trace") && i + 1 < argc)
      trace_path = argv[++i];
    else
      steps = std::atoi(argv[i]);
  }

  try {
    vpImage<unsigned char> Itexture;
    vpImageIo::read(Itexture, texture);

    vpColVector X[4];
    const double corners[4][2] = {{-0.3, -0.215}, {0.3, -0.215}, {0.3, 0.215}, {-0.3, 0.215}};
    for (int i = 0; i < 4; ++i) {
      X[i].resize(3);
      X[i][0] = corners[i][0];
      X[i][1] = corners[i][1];
      X[i][2] = 0;
    }
    vpImageSimulator sim;
    sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
    sim.init(Itexture, X);

    vpCameraParameters cam(870, 870, 160, 120);
    vpImage<unsigned char> I(240, 320, 0);
    vpImage<unsigned char> Id;

    vpHomogeneousMatrix cdMo;
    cdMo[2][3] = 1;
    sim.setCameraPosition(cdMo);
    sim.getImage(I, cam);
    Id = I;

    vpHomogeneousMatrix cMo;
    cMo.buildFrom(0, 0, 1.2, vpMath::rad(15), vpMath::rad(-5), vpMath::rad(20));
    vpHomogeneousMatrix wMo;
    vpHomogeneousMatrix wMc;
    sim.setCameraPosition(cMo);
    I = 0u;
    sim.getImage(I, cam);

    vpImage<unsigned char> Idiff;
    Idiff = I;
    vpImageTools::imageDifference(I, Id, Idiff);

    vpSimulatorCamera robot;
    robot.setSamplingTime(0.04);
    wMc = wMo * cMo.inverse();
    robot.setPosition(wMc);

    vpFeatureLuminance sI;
    sI.init(I.getHeight(), I.getWidth(), 1);
    sI.setCameraParameters(cam);
    sI.buildFrom(I);
    vpFeatureLuminance sId;
    sId.init(I.getHeight(), I.getWidth(), 1);
    sId.setCameraParameters(cam);
    sId.buildFrom(Id);

    vpServo servo;
    servo.setServo(vpServo::EYEINHAND_CAMERA);
    servo.addFeature(sI, sId);
    servo.setLambda(30);
    servo.setInteractionMatrixType(vpServo::CURRENT);
    robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);

    std::ofstream trace;
    if (!trace_path.empty()) trace.open(trace_path);

    double t0, r0;
    pose_error(cMo, cdMo, t0, r0);
    int stop_step = -1;  // the first step after which ‖e‖² <= 10000
    double stop_t = NAN, stop_r = NAN;
    std::vector<double> t_step, t_render, t_feature, t_law;
    double e2 = 0;
    int done = 0;
    vpColVector v;
    for (int k = 1; k <= steps; ++k) {
      auto a = Clock::now();
      sim.setCameraPosition(cMo);
      sim.getImage(I, cam);
      vpImageTools::imageDifference(I, Id, Idiff);
      auto b = Clock::now();
      sI.buildFrom(I);
      auto c = Clock::now();
      v = servo.computeControlLaw();
      e2 = servo.getError().sumSquare();
      auto d = Clock::now();
      robot.setVelocity(vpRobot::CAMERA_FRAME, v);
      wMc = robot.getPosition();
      cMo = wMc.inverse() * wMo;
      auto f = Clock::now();
      t_step.push_back(us(a, f));
      t_render.push_back(us(a, b));
      t_feature.push_back(us(b, c));
      t_law.push_back(us(c, d));
      done = k;
      double te, re;
      pose_error(cMo, cdMo, te, re);
      if (trace.is_open())
        trace << k << "," << num(e2) << "," << num(std::sqrt(v.sumSquare())) << "," << num(te) << "," << num(re)
              << "," << num(us(a, f)) << "\n";
      if (stop_step < 0 && e2 <= 10000) {
        stop_step = k;
        stop_t = te;
        stop_r = re;
        if (!run_through) break;
      }
    }
    double te, re;
    pose_error(cMo, cdMo, te, re);
    std::cout << "{\"start\": {\"t_m\": " << num(t0) << ", \"r_deg\": " << num(r0) << "},\n"
              << " \"stop_test\": {\"step\": " << stop_step << ", \"t_m\": " << num(stop_t)
              << ", \"r_deg\": " << num(stop_r) << "},\n"
              << " \"end\": {\"steps\": " << done << ", \"e2\": " << num(e2) << ", \"t_m\": " << num(te)
              << ", \"r_deg\": " << num(re) << "},\n"
              << " \"time_us\": {\"step_median\": " << num(median(t_step)) << ", \"step_mean\": " << num(mean(t_step))
              << ", \"render_median\": " << num(median(t_render)) << ", \"feature_median\": "
              << num(median(t_feature)) << ", \"law_median\": " << num(median(t_law)) << "}}\n";
    servo.kill();
  } catch (const vpException &e) {
    std::cerr << "ViSP exception: " << e.getMessage() << "\n";
    return 1;
  }
  return 0;
}
