// The simulation's specialised forward dynamics (forward_kernel.hpp) against the generic
// engine, which the other dynamics tests check against closed forms, identities and
// published values: every shipped robot, random chains with arbitrary joint placements
// (parallel, anti-parallel and skew axes) of every supported size, the RK4 step, the
// large-step fallback of the angle addition, and a singular inertia matrix.
#include "cdcsynth/dynamics/forward_kernel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/plant.hpp"
#include "test_util.hpp"

using namespace cdcsynth;
using test::random_vec;

namespace {

// Largest |a_i - b_i| relative to max(1, |b|_inf).
double rel_diff(const VecN& a, const VecN& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

VecN kernel_acceleration(const ForwardKernel& k, const VecN& q, const VecN& v, const VecN& tau) {
  VecN out(q.size());
  k.acceleration(q.data(), v.data(), tau.data(), out.data());
  return out;
}

// A chain with random placements; `kind` picks the joint axes: 0 skew, 1 all parallel
// (alpha = 0), 2 anti-parallel (alpha = pi), perpendicular and skew in turn, 3 all
// perpendicular (alpha = 90 deg).
Model random_chain(std::mt19937& rng, int n, int kind) {
  std::uniform_real_distribution<double> u(-1, 1), pos(0.1, 1);
  Model m;
  m.n = n;
  for (int i = 0; i < n; ++i) {
    const double a = 3 * u(rng), b = 3 * u(rng);
    Eigen::Matrix3d R;
    switch (kind) {
      case 0: R = Eigen::Quaterniond::UnitRandom().toRotationMatrix(); break;
      case 1: R = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); break;
      case 2:  // anti-parallel, perpendicular and skew axes in turn
        R = (Eigen::AngleAxisd(a, Vec3::UnitZ()) *
             Eigen::AngleAxisd(i % 3 == 0 ? M_PI : i % 3 == 1 ? M_PI / 2 : b, Vec3::UnitX()) *
             Eigen::AngleAxisd(b, Vec3::UnitZ()))
                .toRotationMatrix();
        break;
      default:
        R = (Eigen::AngleAxisd(a, Vec3::UnitZ()) * Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()) *
             Eigen::AngleAxisd(b, Vec3::UnitZ()))
                .toRotationMatrix();
    }
    if (i == 0) R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();  // any base mounting
    m.R_placement[i] = R;
    m.p_placement[i] = Vec3(u(rng), u(rng), u(rng)) * 0.4;
    m.mass[i] = pos(rng) * 3;
    m.com[i] = Vec3(u(rng), u(rng), u(rng)) * 0.2;
    m.first_moment[i] = m.mass[i] * m.com[i];
    Eigen::Matrix3d A = Eigen::Matrix3d::Random() * 0.1;
    const Eigen::Matrix3d Ic = A * A.transpose() + 0.01 * Eigen::Matrix3d::Identity();
    const Vec3& c = m.com[i];
    m.inertia_origin[i] =
        Ic + m.mass[i] * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  m.gravity = Vec3(0.3, -0.5, -9.81);
  return m;
}

void expect_same_dynamics(const Model& model, std::mt19937& rng, const std::string& what) {
  const ForwardKernel kernel(model);
  Data data(model.n);
  for (int k = 0; k < 20; ++k) {
    const VecN q = random_vec(rng, model.n, 3.0), v = random_vec(rng, model.n, 3.0),
               tau = random_vec(rng, model.n, 5.0);
    const VecN ref = forward_dynamics(model, data, q, v, tau);
    EXPECT_LT(rel_diff(kernel_acceleration(kernel, q, v, tau), ref), 1e-11) << what;
  }
}

}  // namespace

TEST(ForwardKernel, EqualsGenericEngineOnEveryShippedRobot) {
  std::mt19937 rng(3);
  for (const char* name :
       {"planar2", "paper3dof", "paper3dof-rods", "paper3dof-rods-urdf", "puma560"}) {
    const Spec s = load_spec(test::source_path(std::string("specs/") + name + ".yaml"));
    // Nominal, a payload, and a corner of the uncertainty set.
    std::vector<double> corner(s.uncertainty.parameters.size());
    for (size_t i = 0; i < corner.size(); ++i)
      corner[i] = (i % 2 ? 1 : -1) * s.uncertainty.parameters[i].bound;
    for (const PlantPoint& p : {PlantPoint{{}, 0.0}, PlantPoint{{}, 0.5}, PlantPoint{corner, 0.3}})
      expect_same_dynamics(build_model(perturbed(s.robot, s.uncertainty, p)), rng, name);
  }
}

TEST(ForwardKernel, EqualsGenericEngineOnRandomChainsOfEverySize) {
  std::mt19937 rng(5);
  for (int n = 1; n <= kMaxDof; ++n)
    for (int kind = 0; kind < 4; ++kind)
      expect_same_dynamics(random_chain(rng, n, kind), rng,
                           "n = " + std::to_string(n) + ", kind " + std::to_string(kind));
}

TEST(ForwardKernel, Rk4EqualsGenericPlant) {
  const Spec s = load_spec(test::source_path("specs/puma560.yaml"));
  const RobotDescription truth = perturbed(s.robot, s.uncertainty, PlantPoint{{}, 0.5});
  std::mt19937 rng(7);
  // Slow joints (the angle-addition path) and one joint fast enough that a stage's angle
  // step exceeds 2^-7 = 1/128 rad (the sincos fallback): 1000 rad/s * 0.1 ms = 0.1 rad.
  for (double fast : {0.0, 1000.0}) {
    RigidBodyPlant a(truth, PlantEngine::kernel), b(truth, PlantEngine::generic);
    VecN q = random_vec(rng, 6, 2.0), v = random_vec(rng, 6, 2.0);
    v[5] += fast;
    a.set_state(q, v);
    b.set_state(q, v);
    const VecN tau = random_vec(rng, 6, 20.0);
    for (int tick = 0; tick < 20; ++tick) {
      a.advance(tau, 1e-3, 10);
      b.advance(tau, 1e-3, 10);
    }
    EXPECT_LT(rel_diff(a.q(), b.q()), 1e-10) << "fast = " << fast;
    EXPECT_LT(rel_diff(a.qd(), b.qd()), 1e-10) << "fast = " << fast;
    EXPECT_GT((a.q() - q).cwiseAbs().maxCoeff(), 1e-3);  // it moved
  }
}

TEST(ForwardKernel, SingularInertiaMatrixThrowsLikeTheGenericEngine) {
  std::mt19937 rng(9);
  Model m = random_chain(rng, 3, 0);
  m.mass[2] = 0;  // the last body has no inertia at all: D is singular
  m.first_moment[2].setZero();
  m.inertia_origin[2].setZero();
  const ForwardKernel kernel(m);
  Data data(3);
  const VecN q = VecN::Zero(3), v = VecN::Zero(3), tau = VecN::Ones(3);
  EXPECT_THROW(forward_dynamics(m, data, q, v, tau), NumericalError);
  EXPECT_THROW(kernel_acceleration(kernel, q, v, tau), NumericalError);
}
