// Torque saturation and velocity limits in the simulation: commands past a torque limit are
// clipped (unless the case says not to) and counted per joint; speeds past the velocity
// limit are counted; a limit never reached changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "test_util.hpp"

using namespace cdcsynth;

namespace {

Spec planar2() { return load_spec(test::source_path("specs/planar2.yaml")); }

SimulationCase ctm_case() {
  SimulationCase c;
  c.controller = "ctm";
  return c;
}

/// Records the largest commanded torque of joint 1.
struct Peak : SampleObserver {
  double tau0 = 0;
  void on_sample(const SampleView& v) override { tau0 = std::max(tau0, std::fabs(v.tau[0])); }
};

TEST(Saturation, ALimitNeverReachedChangesNothing) {
  const Spec free = planar2();
  Spec limited = free;
  limited.robot.torque_limit = {1e3, 1e3};
  const RunMetrics a = simulate(run_inputs(free), ctm_case()).metrics, b = simulate(run_inputs(limited), ctm_case()).metrics;
  EXPECT_EQ(a.theta_max_deg, b.theta_max_deg);
  EXPECT_EQ(b.saturated_fraction, (std::vector<double>{0.0, 0.0}));
}

TEST(Saturation, CommandsPastTheLimitAreClippedAndCounted) {
  Spec s = planar2();
  Peak peak;
  const RunMetrics free = simulate(run_inputs(s), ctm_case(), &peak).metrics;
  // Joint 1 needs up to peak.tau0 N m; allow half of it.
  s.robot.torque_limit = {0.5 * peak.tau0, INFINITY};
  const RunMetrics clipped = simulate(run_inputs(s), ctm_case()).metrics;
  SimulationCase off = ctm_case();
  off.saturate = false;
  const RunMetrics unclipped = simulate(run_inputs(s), off).metrics;
  EXPECT_GT(clipped.saturated_fraction[0], 0.0);
  EXPECT_LT(clipped.saturated_fraction[0], 1.0);
  EXPECT_EQ(clipped.saturated_fraction[1], 0.0);  // no limit, never counted
  EXPECT_GT(clipped.theta_max_deg, 2 * free.theta_max_deg);  // the drive cannot follow
  // Without saturation the same commands are counted but applied: the run is the free one.
  EXPECT_EQ(unclipped.theta_max_deg, free.theta_max_deg);
  EXPECT_GT(unclipped.saturated_fraction[0], 0.0);
}

TEST(Saturation, SpeedsPastTheVelocityLimitAreCounted) {
  Spec s = planar2();
  // The cycloid 0 -> 0.5 rad in 2 s peaks at 2 * 0.5 / 2 = 0.5 rad/s at t = 1 s.
  s.robot.qd_limit = {0.4, 1.0};
  const RunMetrics m = simulate(run_inputs(s), ctm_case()).metrics;
  EXPECT_NEAR(m.qd_max_per_joint[0], 0.5, 0.01);
  EXPECT_GT(m.velocity_exceeded_fraction[0], 0.1);
  EXPECT_EQ(m.velocity_exceeded_fraction[1], 0.0);
}

TEST(Saturation, PayloadsOutsideTheUncertaintySetAreAWarning) {
  const std::string dir = test::temp_dir("payload_outside");
  std::string text = test::read_file(test::source_path("specs/planar2.yaml"));
  text += "payloads: [0, 2]\n";  // the set's payload range is [0, 0.5] kg
  std::ofstream(dir + "/p.yaml") << text;
  const auto r = test::run_cli("dynamics " + dir + "/p.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("payloads: 2 kg lies outside the uncertainty set's payload range [0, 0.5] kg"),
            std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("payloads: 0 kg"), std::string::npos) << r.out;
}

}  // namespace
