// cdcsynth simulate end to end: JSON keys, the CSV time series, exit codes.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.hpp"

using namespace cdcsynth;

namespace {

using cdcsynth::test::read;

const std::string kSpec = test::source_path("specs/paper3dof.yaml");

TEST(SimulateCli, JsonHasEveryRunAndMetric) {
  const std::string dir = test::temp_dir("simulate_json");
  const auto r = test::run_cli("simulate " + kSpec + " --json " + dir + "/out.json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("theta_M"), std::string::npos);
  EXPECT_NE(r.out.find("(k_s + k_o/Delta) T_alpha = 1.1"), std::string::npos);
  const auto j = nlohmann::json::parse(read(dir + "/out.json"));
  ASSERT_EQ(j["runs"].size(), 15u);
  for (const auto& run : j["runs"]) {
    for (const char* k : {"controller", "payload_kg", "tbeta_s", "metrics"}) EXPECT_TRUE(run.contains(k)) << k;
    EXPECT_EQ(run["tbeta_s"].is_null(), run["controller"] == "ctm");
    for (const char* k : {"theta_max_deg", "theta_rms_deg", "tau_max_Nm", "tau_rms_Nm", "s_max",
                          "x_err_max", "tau_variation_Nm"})
      EXPECT_TRUE(run["metrics"][k].is_number()) << k;
  }
}

// The gain overrides of analyze and check, with the same checks (issue 12 §7).
TEST(SimulateCli, TakesTheGainOverridesOfCheck) {
  const std::string dir = test::temp_dir("simulate_gains");
  const std::string one = " --controller theorem1 --payload 0.3 --tbeta 10ms --json ";
  const auto base = test::run_cli("simulate " + kSpec + one + dir + "/base.json");
  const auto over = test::run_cli("simulate " + kSpec + one + dir + "/over.json --ko 40 --ks 50 --kv 10,12,14");
  ASSERT_EQ(base.exit_code, 0) << base.out;
  ASSERT_EQ(over.exit_code, 0) << over.out;
  const auto b = nlohmann::json::parse(read(dir + "/base.json")), o = nlohmann::json::parse(read(dir + "/over.json"));
  EXPECT_EQ(b["gains"]["ko"], 10.0);
  EXPECT_EQ(o["gains"]["ko"], 40.0);
  EXPECT_EQ(o["gains"]["ks"], 50.0);
  EXPECT_EQ(o["gains"]["kv"], nlohmann::json::parse("[10.0, 12.0, 14.0]"));
  EXPECT_NE(b["runs"][0]["metrics"]["theta_max_deg"], o["runs"][0]["metrics"]["theta_max_deg"]);
  // (k_s + k_o/Delta) T_alpha = (50 + 40/0.01) * 1e-3 = 4.05: the flag follows the overrides.
  EXPECT_NE(over.out.find("(k_s + k_o/Delta) T_alpha = 4.05"), std::string::npos) << over.out;
  const auto bad = test::run_cli("simulate " + kSpec + one + dir + "/bad.json --ko -1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("--ko: must be >= 0 rad/s^2"), std::string::npos) << bad.out;
  const auto badkv = test::run_cli("simulate " + kSpec + one + dir + "/bad.json --kv 1,2");
  EXPECT_EQ(badkv.exit_code, 2);
  EXPECT_NE(badkv.out.find("--kv: give one value or 3 (one per joint)"), std::string::npos) << badkv.out;
}

TEST(SimulateCli, OneRunWritesTheTimeSeries) {
  const std::string dir = test::temp_dir("simulate_csv");
  const auto r = test::run_cli("simulate " + kSpec + " --controller theorem2 --payload 0.3 --tbeta 50ms --csv " +
                               dir + "/trace.csv");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::istringstream csv(read(dir + "/trace.csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,q1_rad,q2_rad,q3_rad,q_des1_rad", 0), 0u) << header;
  EXPECT_NE(header.find("tau3_Nm"), std::string::npos);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2001);
}

TEST(SimulateCli, UsageErrorsExitTwo) {
  EXPECT_EQ(test::run_cli("simulate " + kSpec + " --controller pid").exit_code, 2);
  EXPECT_EQ(test::run_cli("simulate " + kSpec + " --csv /tmp/x.csv").exit_code, 2);  // 15 runs
  EXPECT_EQ(test::run_cli("simulate " + kSpec + " --controller theorem1 --tbeta 1.5ms").exit_code, 2);
  EXPECT_EQ(test::run_cli("simulate").exit_code, 2);
}

TEST(SimulateCli, DivergenceExitsThree) {
  const std::string dir = test::temp_dir("simulate_diverge");
  std::string spec = read(kSpec);
  const std::string from = "gains: {kv: 20, kp: 100, ks: 100,";
  ASSERT_NE(spec.find(from), std::string::npos);
  spec.replace(spec.find(from), from.size(), "gains: {kv: 20, kp: 100, ks: 3000,");
  std::ofstream(dir + "/unstable.yaml") << spec;
  // Unsaturated: the drives' torque limits would otherwise keep the sampled loop bounded.
  const auto r = test::run_cli("simulate " + dir + "/unstable.yaml --controller theorem1 --payload 0 "
                               "--tbeta 10ms --no-saturation");
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("diverged at t ="), std::string::npos) << r.out;
  // Saturated (the default), the same loop stays bounded and says how often it saturated.
  const auto sat = test::run_cli("simulate " + dir + "/unstable.yaml --controller theorem1 --payload 0 --tbeta 10ms");
  EXPECT_EQ(sat.exit_code, 0) << sat.out;
  EXPECT_NE(sat.out.find("% of the ticks (saturated to the limit)"), std::string::npos) << sat.out;
}

// A one-link arm with a 2-parameter uncertainty set keeps --validate fast.
TEST(SimulateCli, ValidateReportsRatiosAndWhereCertificationComesFrom) {
  const std::string dir = test::temp_dir("simulate_validate");
  std::ofstream(dir + "/one.yaml") << R"(name: one_link
robot:
  kinematics: dh_standard
  gravity: [0, -9.81, 0]
  links:
    - {name: link, a: 0.5, alpha: 0, d: 0, mass: 1.0, com: [0, 0, 0], inertia: [0, 0, 0, 0, 0, 0], q_limits: [-3, 3]}
uncertainty: {mass: 0.05, length: 0.01, payload: [0, 0.1]}
trajectory: {type: cycloidal, q_init: [0.1], q_final: [0.6], duration: 0.5s}
controllers: [ctm, theorem1, theorem2]
gains: {kv: 20, kp: 100, ks: 100, ko: 10, gamma: 0.1, delta: 0.01}
sampling: {talpha: 1ms, tbeta: [10ms], substeps: 4}
)";
  const auto r = test::run_cli("simulate " + dir + "/one.yaml --validate --samples 3 --json " + dir + "/v.json");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("cdcsynth check"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("8 corners + 3 random points"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read(dir + "/v.json"));
  ASSERT_EQ(j["checks"].size(), 2u);
  EXPECT_TRUE(j["checks"][0]["variants"].contains("split"));
  // This small arm's default gains are certified by the split analysis (Theorem 1 and
  // Corollary 1 for theorem1, Theorem 2 and Corollary 2 for theorem2); the simulation at
  // the corners and random points must then keep ||s|| <= gamma and x in the neighbourhood.
  for (const auto& c : j["checks"]) {
    const auto& split = c["variants"]["split"];
    EXPECT_TRUE(split["certified_by"].is_string()) << c.dump();
    EXPECT_FALSE(split["certified_violated"].get<bool>()) << c.dump();
    EXPECT_TRUE(c["variants"]["paper"]["certified_by"].is_null()) << "the paper variant is vacuous";
  }
  EXPECT_FALSE(j["certified_claim_violated"].get<bool>());
  EXPECT_NE(r.out.find("claim certified by"), std::string::npos) << r.out;
}

}  // namespace
