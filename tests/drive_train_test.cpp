// The drive train (armature, viscous and Coulomb friction): read from Drake's Panda URDF,
// added to D's diagonal exactly, dissipating energy at the rate the friction law
// predicts, and the simulation kernel agreeing with the generic engine.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/dynamics/forward_kernel.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/plant.hpp"
#include "test_util.hpp"

using namespace cdcsynth;

namespace {

Spec panda() { return load_spec(test::source_path("specs/panda.yaml")); }

VecN ready() {
  VecN q(7);
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  return q;
}

TEST(DriveTrain, PandaArmatureIsRotorInertiaTimesGearRatioSquared) {
  const Spec s = panda();
  // drake:rotor_inertia of each panda_motorK, drake:gear_ratio 100 for all.
  const double rotor[7] = {0.0000605721456, 0.0000605721456, 0.0000462474144, 0.0000462474144,
                           0.0000205544064, 0.0000205544064, 0.0000205544064};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(s.robot.bodies[i].armature, rotor[i] * 100.0 * 100.0) << i;
}

TEST(DriveTrain, ArmatureAddsExactlyToTheDiagonalOfD) {
  const Spec s = panda();
  RobotDescription bare = s.robot;
  for (Body& b : bare.bodies) b.armature = 0.0;
  ASSERT_FALSE(bare.has_drive_train());
  const Model with = build_model(s.robot), without = build_model(bare);
  Data d1(7), d2(7);
  std::mt19937 rng(1);
  for (int k = 0; k < 10; ++k) {
    const VecN q = ready() + test::random_vec(rng, 7, 0.5);
    const MatN D1 = mass_matrix(with, d1, q), D2 = mass_matrix(without, d2, q);
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j)
        EXPECT_EQ(D1(i, j), D2(i, j) + (i == j ? s.robot.bodies[i].armature : 0.0)) << i << "," << j;
    // RNEA agrees: tau(q, 0, a) - g(q) = D a.
    const VecN a = test::random_vec(rng, 7, 2.0);
    const VecN g = gravity_torque(with, d1, q);
    const VecN tau = rnea(with, d1, q, VecN(VecN::Zero(7)), a);
    EXPECT_LT((tau - g - D1 * a).cwiseAbs().maxCoeff(), 1e-12);
  }
}

/// Total energy T + V (J) of the plant's current state.
double energy(const Model& m, const VecN& q, const VecN& v) {
  Data d(m.n);
  return kinetic_energy(m, d, q, v) + potential_energy(m, d, q);
}

// With tau = 0, dE/dt = -sum_i q'_i f_i(q'_i) (the friction torques' power): integrate the
// friction power along the simulated motion and compare with the energy change.
void expect_energy_balance(const RobotDescription& r, PlantEngine engine, const char* what) {
  const Model m = build_model(r);
  RigidBodyPlant plant(r, engine);
  VecN q = ready(), v = VecN::Zero(7);
  v << 1.0, -0.8, 0.6, 0.5, -1.2, 0.9, 1.5;
  plant.set_state(q, v);
  const double h = 1e-4;
  const VecN tau = VecN::Zero(7);
  // The friction law as docs/spec.md states it: b q' + c q' / sqrt(q'^2 + v_s^2).
  const double vs = r.coulomb_velocity;
  auto power = [&](const VecN& qd) {
    double p = 0;
    for (int i = 0; i < 7; ++i) {
      const Body& b = r.bodies[i];
      p += qd[i] * (b.viscous * qd[i] + b.coulomb * qd[i] / std::sqrt(qd[i] * qd[i] + vs * vs));
    }
    return p;
  };
  const double e0 = energy(m, q, v);
  double dissipated = 0, p_prev = power(v);
  for (int k = 0; k < 3000; ++k) {  // 0.3 s, trapezoidal rule on the friction power
    plant.advance(tau, h, 1);
    const double p = power(plant.qd());
    dissipated += 0.5 * h * (p_prev + p);
    p_prev = p;
  }
  const double e1 = energy(m, plant.q(), plant.qd());
  EXPECT_GT(dissipated, 0.5) << what;  // J: the friction matters here
  EXPECT_NEAR(e1 - e0, -dissipated, 1e-5 * dissipated) << what;
}

TEST(DriveTrain, ViscousAndCoulombFrictionDissipateTheEnergyTheyPredict) {
  RobotDescription r = panda().robot;
  for (Body& b : r.bodies) b.viscous = 0.5;
  expect_energy_balance(r, PlantEngine::generic, "viscous, generic engine");
  expect_energy_balance(r, PlantEngine::kernel, "viscous, kernel");
  for (Body& b : r.bodies) b.viscous = 0.0, b.coulomb = 0.3;
  r.coulomb_velocity = 0.05;
  expect_energy_balance(r, PlantEngine::generic, "Coulomb, generic engine");
  expect_energy_balance(r, PlantEngine::kernel, "Coulomb, kernel");
}

TEST(DriveTrain, KernelEqualsGenericEngineWithADriveTrain) {
  RobotDescription r = panda().robot;
  std::mt19937 rng(4);
  for (int i = 0; i < 7; ++i) r.bodies[i].viscous = 0.1 * (i + 1), r.bodies[i].coulomb = 0.2 * (7 - i);
  const Model m = build_model(r);
  const ForwardKernel kernel(m);
  Data d(7);
  for (int k = 0; k < 20; ++k) {
    const VecN q = ready() + test::random_vec(rng, 7, 1.0), v = test::random_vec(rng, 7, 2.0),
               tau = test::random_vec(rng, 7, 10.0);
    const VecN ref = forward_dynamics(m, d, q, v, tau);
    VecN out(7);
    kernel.acceleration(q.data(), v.data(), tau.data(), out.data());
    EXPECT_LT((out - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff()), 1e-11);
  }
}

TEST(DriveTrain, SpecKeysOverrideAndUncertaintyScalesThem) {
  const std::string dir = test::temp_dir("drive_keys");
  std::ofstream(dir + "/s.yaml")
      << "name: p\nrobot:\n  urdf: " << test::source_path("specs/urdf/panda_arm.urdf")
      << "\n  tip: panda_link8\n  drive_train: {viscous: 0.2, coulomb: [1, 1, 1, 1, 0.5, 0.5, 0.5],"
         " coulomb_velocity: 0.02}\nuncertainty: {viscous: 0.3, armature: 0.1}\n"
         "trajectory: {q_init: [0, -0.785, 0, -2.356, 0, 1.571, 0.785], q_final: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]}\n";
  const Spec s = load_spec(dir + "/s.yaml");
  EXPECT_EQ(s.robot.bodies[3].viscous, 0.2);
  EXPECT_EQ(s.robot.bodies[5].coulomb, 0.5);
  EXPECT_EQ(s.robot.coulomb_velocity, 0.02);
  EXPECT_EQ(s.robot.bodies[0].armature, 0.0000605721456 * 1e4);  // still the URDF's
  ASSERT_EQ(s.uncertainty.size(), 14);  // armature and viscous of every joint
  EXPECT_EQ(s.uncertainty.parameters[0].name(), "joint1.armature");
  PlantPoint p;
  p.relative.assign(14, 0.0);
  p.relative[1] = 0.3;  // joint1.viscous
  const RobotDescription t = perturbed(s.robot, s.uncertainty, p);
  EXPECT_DOUBLE_EQ(t.bodies[0].viscous, 0.26);
}

}  // namespace
