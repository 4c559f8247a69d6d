// The controllers on 1-DOF plants whose closed-loop response is known in closed form, and
// their multi-rate schedules (feedforward at T_beta, CTM delayed by T_gamma).
#include "cdcsynth/control/controllers.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/plant.hpp"
#include "cdcsynth/sim/simulation.hpp"

using namespace cdcsynth;

namespace {

constexpr double kG = 9.81;

// One revolute joint about the base z axis, a point mass m at distance l on the body x
// axis, gravity along -y (a pendulum, h = m g l cos q) or none (h = 0, D = m l^2).
RobotDescription one_link(double m, double l, bool gravity) {
  RobotDescription r;
  r.name = "one_link";
  Body b;
  b.name = "link";
  b.mass = m;
  b.com = Vec3(l, 0, 0);
  r.bodies.push_back(b);
  r.tool = Transform::trans(Vec3(l, 0, 0));
  r.gravity = gravity ? Vec3(0, -kG, 0) : Vec3::Zero();
  r.torque_limit = {INFINITY};
  r.q_min = {-10};
  r.q_max = {10};
  return r;
}

VecN scalar(double x) { return VecN::Constant(1, x); }

// q_d = q0 + a t^2 / 2: constant acceleration, so a held feedforward is exact.
class ConstantAcceleration : public Trajectory {
 public:
  TrajectoryPoint at(double t) const override {
    return {scalar(0.1 + 0.5 * 2.0 * t * t), scalar(2.0 * t), scalar(2.0)};
  }
  double duration() const override { return 1.0; }
  int dof() const override { return 1; }
};

CtmSpec ctm_gains(double kp, double kv, double tgamma) {
  CtmSpec c;
  c.kp = scalar(kp);
  c.kv = scalar(kv);
  c.tgamma = tgamma;
  return c;
}

// Closed loop with the RigidBodyPlant; returns the largest |e| over the ticks.
double run_loop(DiscreteController& ctl, RigidBodyPlant& plant, const Trajectory& tr, double talpha,
                long K, double* e_at = nullptr, long k_at = -1) {
  double worst = 0;
  for (long k = 0; k <= K; ++k) {
    const TrajectoryPoint d = tr.at(k * talpha);
    const double e = plant.q()[0] - d.q[0];
    worst = std::max(worst, std::fabs(e));
    if (e_at && k == k_at) *e_at = e;
    const VecN tau = run_tick(ctl, k, {plant.q(), plant.qd()}, d);
    plant.advance(tau, talpha, 10);
  }
  return worst;
}

TEST(Controllers, CtmWithPerfectModelTracksExactlyWhateverTheTiming) {
  const RobotDescription robot = one_link(0.8, 0.3, false);
  const Model model = build_model(robot);
  ConstantAcceleration tr;
  for (CtmTiming timing : {CtmTiming::Paper, CtmTiming::Delay}) {
    for (double tgamma : {0.0, 0.01}) {
      auto ctl = make_computed_torque(model, ctm_gains(100, 20, tgamma), timing, 1e-3, tr);
      RigidBodyPlant plant(robot);
      plant.set_state(tr.at(0).q, tr.at(0).qd);
      EXPECT_LT(run_loop(*ctl, plant, tr, 1e-3, 1000), 1e-12) << "tgamma " << tgamma;
    }
  }
}

// Without delay and with a perfect model, CTM makes e'' + K_v e' + K_p e = 0; K_v = 20,
// K_p = 100 is critically damped: e(t) = e0 (1 + 10 t) exp(-10 t). The hold costs O(T_alpha).
TEST(Controllers, CtmWithoutDelayFollowsTheSecondOrderErrorDynamics) {
  const RobotDescription robot = one_link(0.8, 0.3, false);
  const Model model = build_model(robot);
  ConstantAcceleration tr;
  const double talpha = 1e-4, e0 = 0.01;
  auto ctl = make_computed_torque(model, ctm_gains(100, 20, 0.0), CtmTiming::Delay, talpha, tr);
  for (double t : {0.1, 0.25, 0.5}) {
    RigidBodyPlant plant(robot);
    plant.set_state(VecN(tr.at(0).q + scalar(e0)), tr.at(0).qd);
    ctl->reset();
    double e = 0;
    const long k = std::lround(t / talpha);
    run_loop(*ctl, plant, tr, talpha, k, &e, k);
    EXPECT_NEAR(e, e0 * (1 + 10 * t) * std::exp(-10 * t), 2e-3 * e0) << "t = " << t;
  }
}

// Synthetic measurements (no plant): the torque of each tick must be the CTM law evaluated
// at the measurement and the desired trajectory of the instant the timing names.
TEST(Controllers, CtmTorqueIsTheDelayedOne) {
  const Model model = build_model(one_link(0.8, 0.3, true));
  auto tr = cycloidal(scalar(0.2), scalar(1.2), 1.0);
  const double talpha = 1e-3;
  const long g = 10;  // T_gamma = 10 ms
  auto measured = [&](long k) {
    return Measurement{scalar(0.2 + 0.3 * k * talpha), scalar(0.5 - 0.2 * k * talpha)};
  };
  auto law = [&](long source) {
    Data data(1);
    const Measurement y = measured(source);
    const TrajectoryPoint d = tr->at(source * talpha);
    const VecN a = d.qdd - 20.0 * (y.qd - d.qd) - 100.0 * (y.q - d.q);
    return VecN(rnea(model, data, y.q, y.qd, a));
  };
  auto paper = make_computed_torque(model, ctm_gains(100, 20, 0.01), CtmTiming::Paper, talpha, *tr);
  auto delay = make_computed_torque(model, ctm_gains(100, 20, 0.01), CtmTiming::Delay, talpha, *tr);
  for (long k = 0; k <= 60; ++k) {
    const long j = k / g;
    const long paper_source = j == 0 ? 0 : (j - 1) * g;  // [j, j+1) T_gamma from (j-1) T_gamma
    const long delay_source = k >= g ? k - g : 0;
    const TrajectoryPoint d = tr->at(k * talpha);
    EXPECT_NEAR(run_tick(*paper, k, measured(k), d)[0], law(paper_source)[0], 1e-12) << "k = " << k;
    EXPECT_NEAR(run_tick(*delay, k, measured(k), d)[0], law(delay_source)[0], 1e-12) << "k = " << k;
  }
}

// On the trajectory (e = e' = 0, so s = 0 and u_c = 0) the torque is the feedforward (30):
// held on [j, j+1) T_beta, changing exactly at the multiples, equal to the model's inverse
// dynamics at q_d(j T_beta); with interpolation, linear between consecutive samples.
TEST(Controllers, FeedforwardChangesExactlyAtMultiplesOfTbeta) {
  const Model model = build_model(one_link(0.8, 0.3, true));
  auto tr = cycloidal(scalar(0.2), scalar(1.2), 1.0);
  ProposedGains gains;
  gains.kv = scalar(20);
  gains.kp = scalar(100);
  ProposedOptions o;
  o.talpha = 1e-3;
  o.tbeta = 0.05;
  const long b = 50;
  auto on_trajectory = [&](long k) {
    const TrajectoryPoint d = tr->at(k * o.talpha);
    return Measurement{d.q, d.qd};
  };
  auto inverse_dynamics = [&](long j) {
    Data data(1);
    const TrajectoryPoint d = tr->at(j * o.tbeta);
    return rnea(model, data, d.q, d.qd, d.qdd)[0];
  };
  for (const char* name : {"theorem1", "theorem2"}) {
    o.saturation = std::string(name) == "theorem1" ? Saturation::VectorNorm : Saturation::PerJoint;
    o.interpolate_feedforward = false;
    auto held = make_proposed(model, gains, o, *tr, name);
    o.interpolate_feedforward = true;
    auto interpolated = make_proposed(model, gains, o, *tr, name);
    double previous = 0;
    for (long k = 0; k <= 400; ++k) {
      const double tau = run_tick(*held, k, on_trajectory(k), tr->at(k * o.talpha))[0];
      EXPECT_NEAR(tau, inverse_dynamics(k / b), 1e-12) << name << " k = " << k;
      if (k > 0 && k % b != 0) {
        EXPECT_EQ(tau, previous) << name << " k = " << k;
      }
      if (k > 0 && k % b == 0) {
        EXPECT_GT(std::fabs(tau - previous), 1e-6) << name << " k = " << k;
      }
      previous = tau;
      const double w = double(k % b) / b;
      const double lin = (1 - w) * inverse_dynamics(k / b) + w * inverse_dynamics(k / b + 1);
      EXPECT_NEAR(run_tick(*interpolated, k, on_trajectory(k), tr->at(k * o.talpha))[0], lin, 1e-12)
          << name << " k = " << k;
    }
  }
}

TEST(Controllers, SlidingSurfaceAccumulatesTheIntegralAtTheCurrentTick) {
  SlidingSurface s(scalar(20), scalar(100), 1e-3);
  EXPECT_DOUBLE_EQ(s.update(0, scalar(0.5), scalar(1.0))[0], 1.0 + 20 * 0.5);  // int(0) = 0
  EXPECT_DOUBLE_EQ(s.update(1, scalar(0.2), scalar(0.0))[0], 20 * 0.2 + 0.1 * 0.2);
  EXPECT_DOUBLE_EQ(s.update(2, scalar(0.1), scalar(0.0))[0], 20 * 0.1 + 0.1 * 0.3);
}

// A 1-DOF spec whose true plant carries a payload the model does not know: at rest on a
// constant q_d the payload's gravity torque is a constant disturbance.
Spec pendulum_spec(double payload_limit) {
  Spec s;
  s.name = "pendulum";
  s.robot = one_link(1.0, 0.5, true);
  s.uncertainty.payload_max = payload_limit;
  s.trajectory.type = "cycloidal";
  s.trajectory.q_init = scalar(0.4);
  s.trajectory.q_final = scalar(0.4);
  s.trajectory.duration = 4.0;
  s.gains.kv = scalar(20);
  s.gains.kp = scalar(100);
  s.ctm.kp = scalar(100);
  s.ctm.kv = scalar(20);
  s.sampling.tbeta = {0.01};
  return s;
}

struct LastSample : SampleObserver {
  double s = 0, e = 0;
  void on_sample(const SampleView& v) override { s = v.s[0], e = v.e[0]; }
};

// At rest tau = h^(q_d) + D^_d u_c must equal the plant's h(q_d), so u_c = p g l cos(q_d) /
// (m l^2), and with e = e' = 0: k_s s + k_o s/(|s| + Delta) = -p g cos(q_d) / (m l). The
// positive root of k_s x^2 + (k_s Delta + k_o - a) x - a Delta = 0 gives |s|.
TEST(Controllers, ConstantDisturbanceGivesTheBoundaryLayerSteadyState) {
  const double m = 1.0, l = 0.5, p = 0.2, q = 0.4;
  Spec spec = pendulum_spec(p);
  const ProposedGains& g = spec.gains;
  const double c = -p * kG * std::cos(q) / (m * l);
  const double a = std::fabs(c), B = g.ks * g.delta + g.ko - a;
  const double s_expected = std::copysign((-B + std::sqrt(B * B + 4 * g.ks * a * g.delta)) / (2 * g.ks), c);
  for (const char* name : {"theorem1", "theorem2", "theorem1-combined", "theorem2-combined"}) {
    LastSample last;
    simulate(run_inputs(spec), {name, p, 0.01, {}, false}, &last);
    EXPECT_NEAR(last.s, s_expected, 1e-6 * std::fabs(s_expected)) << name;
    EXPECT_LT(std::fabs(last.e), 1e-6) << name;
  }
}

// CTM under the same disturbance settles where -K_p e D^ = p g l cos(q_d + e).
TEST(Controllers, CtmSteadyStateErrorUnderAConstantDisturbance) {
  const double m = 1.0, l = 0.5, p = 0.2, q = 0.4;
  Spec spec = pendulum_spec(p);
  double e = 0;
  for (int i = 0; i < 50; ++i) e = -p * kG * std::cos(q + e) / (100.0 * m * l);
  for (const char* name : {"ctm", "ctm-delay"}) {
    LastSample last;
    simulate(run_inputs(spec), {name, p, std::nullopt, {}, false}, &last);
    EXPECT_NEAR(last.e, e, 1e-6 * std::fabs(e)) << name;
  }
}

}  // namespace
