#include "cdcsynth/control/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "test_util.hpp"

using namespace cdcsynth;

namespace {

// Derivatives by central differences; endpoints at rest; the paper's corrected formula.
TEST(Trajectory, CycloidalMatchesCorrectedPaperFormulaAndItsDerivatives) {
  VecN qi(3), qf(3);
  qi << 0.4, -0.1, 0.2;
  qf << -0.1, 0.3, 0.65;
  auto tr = cycloidal(qi, qf, 2.0);
  const double pi = 3.14159265358979323846, h = 1e-5;
  for (double t = 0.05; t < 2.0; t += 0.1) {
    const TrajectoryPoint p = tr->at(t);
    const VecN paper = qi + (qf - qi) * t / 2 - (qf - qi) * std::sin(pi * t) / (2 * pi);
    EXPECT_LT((p.q - paper).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((p.qd - (tr->at(t + h).q - tr->at(t - h).q) / (2 * h)).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((p.qdd - (tr->at(t + h).qd - tr->at(t - h).qd) / (2 * h)).cwiseAbs().maxCoeff(), 1e-7);
  }
  EXPECT_LT(tr->at(0).qd.norm(), 1e-15);
  EXPECT_LT(tr->at(2.0).qd.norm(), 1e-15);
  EXPECT_LT((tr->at(2.0).q - qf).norm(), 1e-15);
  EXPECT_LT((tr->at(3.0).q - qf).norm(), 1e-15);
}

TEST(Trajectory, QuinticDerivatives) {
  VecN qi = VecN::Constant(2, 0.1), qf = VecN::Constant(2, 1.1);
  auto tr = quintic(qi, qf, 1.5);
  const double h = 1e-5;
  for (double t = 0.05; t < 1.5; t += 0.1) {
    const TrajectoryPoint p = tr->at(t);
    EXPECT_LT((p.qd - (tr->at(t + h).q - tr->at(t - h).q) / (2 * h)).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((p.qdd - (tr->at(t + h).qd - tr->at(t - h).qd) / (2 * h)).cwiseAbs().maxCoeff(), 1e-7);
  }
  EXPECT_NEAR(tr->at(0.75).q[0], 0.6, 1e-15);
}

// A spline through samples of a cubic with natural ends reproduces it closely inside.
TEST(Trajectory, CsvSplineInterpolatesSmoothData) {
  const std::string dir = test::temp_dir("traj_csv");
  {
    std::ofstream out(dir + "/t.csv");
    out.precision(17);
    out << "t,q1\n";
    for (int k = 0; k <= 200; ++k) {
      const double t = k * 0.01;
      out << t << "," << std::sin(t) << "\n";
    }
  }
  TrajectorySpec s;
  s.type = "csv";
  s.file = dir + "/t.csv";
  auto tr = make_trajectory(s, 1);
  EXPECT_NEAR(tr->duration(), 2.0, 1e-12);
  for (double t = 0.3; t < 1.7; t += 0.0737) {
    const TrajectoryPoint p = tr->at(t);
    EXPECT_NEAR(p.q[0], std::sin(t), 1e-8);
    EXPECT_NEAR(p.qd[0], std::cos(t), 1e-5);
    EXPECT_NEAR(p.qdd[0], -std::sin(t), 1e-3);
  }
}

}  // namespace
