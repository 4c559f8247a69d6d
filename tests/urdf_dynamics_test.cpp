// The shipped URDF robots (UR5, Panda, iiwa as their projects publish them) checked by
// identities the engine's algorithms do not use: D(q) assembled from finite-difference
// Jacobians of the body poses (the Lagrangian form sum m Jv'Jv + Jw' I Jw), gravity as the
// gradient of the potential energy, and h - g = D' q' - 1/2 d(q'Dq')/dq from finite
// differences of D; plus the UR5's tool position against Universal Robots' published
// DH parameters.
#include <gtest/gtest.h>

#include <random>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

using namespace cdcsynth;

namespace {

Vec3 vee(const Mat3& W) { return Vec3(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) / 2; }

/// sum_i m_i Jv_i' Jv_i + Jw_i' (R_i I_i R_i') Jw_i + diag(armature), Jacobians by central
/// differences of the forward kinematics.
MatN lagrangian_mass_matrix(const RobotDescription& r, const VecN& q) {
  const Model m = build_model(r);
  const int n = m.n;
  Data d(n), dp(n), dm(n);
  forward_kinematics(m, d, q);
  MatN D = MatN::Zero(n, n);
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    Eigen::MatrixXd Jv(3, n), Jw(3, n);
    for (int j = 0; j < n; ++j) {
      VecN qp = q, qm = q;
      qp[j] += h, qm[j] -= h;
      forward_kinematics(m, dp, qp);
      forward_kinematics(m, dm, qm);
      const Vec3 cp = dp.R_world[i] * m.com[i] + dp.p_world[i];
      const Vec3 cm = dm.R_world[i] * m.com[i] + dm.p_world[i];
      Jv.col(j) = (cp - cm) / (2 * h);
      Jw.col(j) = vee((dp.R_world[i] - dm.R_world[i]) / (2 * h) * d.R_world[i].transpose());
    }
    const Body& b = r.bodies[i];
    const Mat3 Iw = d.R_world[i] * b.inertia * d.R_world[i].transpose();
    D += b.mass * Jv.transpose() * Jv + Jw.transpose() * Iw * Jw;
    D(i, i) += b.armature;
  }
  return D;
}

void check_identities(const std::string& spec_name) {
  const Spec s = load_spec(test::source_path("specs/" + spec_name + ".yaml"));
  const RobotDescription& r = s.robot;
  const Model m = build_model(r);
  const int n = m.n;
  Data d(n);
  std::mt19937 rng(21);
  for (int k = 0; k < 5; ++k) {
    const VecN q = s.trajectory.q_init + test::random_vec(rng, n, 0.5);
    const VecN v = test::random_vec(rng, n, 1.5);
    const MatN D = mass_matrix(m, d, q);
    const double scale = D.cwiseAbs().maxCoeff();
    EXPECT_LT((D - lagrangian_mass_matrix(r, q)).cwiseAbs().maxCoeff(), 1e-8 * scale) << spec_name;
    // g = dV/dq, and h - g = sum_k dD/dq_k q'_k q' - 1/2 [q' dD/dq_j q']_j.
    const VecN g = gravity_torque(m, d, q);
    const VecN h = bias_torque(m, d, q, v);
    VecN grad(n), cor(n);
    MatN Ddot = MatN::Zero(n, n);
    const double e = 1e-6;
    for (int j = 0; j < n; ++j) {
      VecN qp = q, qm = q;
      qp[j] += e, qm[j] -= e;
      grad[j] = (potential_energy(m, d, qp) - potential_energy(m, d, qm)) / (2 * e);
      const MatN Dp = mass_matrix(m, d, qp);  // a copy: mass_matrix returns data.D
      const MatN dD = (Dp - mass_matrix(m, d, qm)) / (2 * e);
      Ddot += dD * v[j];
      cor[j] = -0.5 * v.dot(dD * v);
    }
    cor += Ddot * v;
    const double gs = std::max(1.0, g.cwiseAbs().maxCoeff());
    EXPECT_LT((g - grad).cwiseAbs().maxCoeff(), 1e-7 * gs) << spec_name;
    EXPECT_LT(((h - g) - cor).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, cor.cwiseAbs().maxCoeff()))
        << spec_name;
  }
}

TEST(UrdfDynamics, Ur5SatisfiesTheLagrangianIdentities) { check_identities("ur5"); }
TEST(UrdfDynamics, PandaSatisfiesTheLagrangianIdentities) { check_identities("panda"); }

TEST(UrdfDynamics, Ur5ToolAtZeroMatchesUniversalRobotsDhParameters) {
  // UR5 DH (Universal Robots' published values): d1 = 0.089159, a2 = -0.425, a3 = -0.39225,
  // d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 m. At q = 0 the DH chain puts the flange at
  // (a2 + a3, -(d4 + d6), d1 - d5) in UR's "base" frame, which the URDF's base_link turns
  // by 180 degrees about z: (-(a2 + a3), d4 + d6, d1 - d5) in base_link = the URDF root.
  // To 1e-10 m, not rounding: the URDF writes pi/2 as 1.57079632679, 4.9e-12 rad short.
  const Spec s = load_spec(test::source_path("specs/ur5.yaml"));
  const Model m = build_model(s.robot);
  Data d(6);
  forward_kinematics(m, d, VecN(VecN::Zero(6)));
  const Vec3 tool = d.R_world[5] * s.robot.tool.p + d.p_world[5];
  EXPECT_LT((tool - Vec3(0.425 + 0.39225, 0.10915 + 0.0823, 0.089159 - 0.09465)).norm(), 1e-10)
      << tool.transpose();
}

}  // namespace
