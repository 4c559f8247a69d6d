// One schema (docs/json.md): the same T_beta analysed by `analyze --json`, `report` and a
// one-point `sweep` with the same seed and budget gives equal bound, condition and metrics
// objects, key for key and value for value; `simulate --json` gives the same metrics.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

using nlohmann::json;

const json& run_at(const json& runs, double tbeta_s) {
  for (const json& r : runs)
    if (r.at("tbeta_s").is_number() && std::abs(r.at("tbeta_s").get<double>() - tbeta_s) < 1e-12) return r;
  ADD_FAILURE() << "no run at T_beta = " << tbeta_s << " s";
  static const json none;
  return none;
}

const json& simulated(const json& runs, const json& like, double tbeta_s) {
  for (const json& r : runs)
    if (r.at("controller") == like.at("controller") && r.at("payload_kg") == like.at("payload_kg") &&
        r.at("tbeta_s").is_number() && std::abs(r.at("tbeta_s").get<double>() - tbeta_s) < 1e-12)
      return r;
  ADD_FAILURE() << "no simulated run like " << like.at("controller") << " " << like.at("payload_kg");
  static const json none;
  return none;
}

TEST(JsonSchema, AnalyzeReportSweepAndSimulateAgreeKeyForKey) {
  const std::string dir = temp_dir("json_schema");
  const std::string spec = source_path("specs/paper3dof.yaml");
  // All three certify, with the same small box budget (a box count, not a time: the same
  // upper bounds whatever the thread count).
  const std::string same = " --budget 300 --seed 3 --certify-budget 300";
  const double tbeta = 0.05;
  ASSERT_EQ(run_cli("analyze " + spec + same + " --tbeta 50ms --json " + dir + "/analyze.json").exit_code, 0);
  ASSERT_EQ(run_cli("report " + spec + same + " --no-plots --out " + dir + "/report").exit_code, 0);
  ASSERT_EQ(run_cli("sweep " + spec + same + " --tbeta 50ms --jobs 1 --no-plots --out " + dir + "/sweep").exit_code, 0);
  ASSERT_EQ(run_cli("simulate " + spec + " --tbeta 50ms --json " + dir + "/simulate.json").exit_code, 0);

  const json analyze = run_at(read_json(dir + "/analyze.json").at("runs"), tbeta);
  const json report_all = read_json(dir + "/report/report.json");
  const json report = run_at(report_all.at("analysis").at("runs"), tbeta);
  std::ifstream points(dir + "/sweep/points.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(points, line));
  const json sweep = json::parse(line);

  // The time a bound took differs from run to run; a sweep record keeps no clock (null) and no
  // per-cell columns (docs/json.md), the rest is equal.
  auto timeless = [](json b) {
    b.erase("certify_seconds");
    return b;
  };
  int compared = 0;
  for (const char* v : {"paper", "tight", "split"}) {
    for (const char* b : {"N", "M", "N_inf", "M_inf"}) {
      const json a = timeless(analyze.at("variants").at(v).at("bounds").at(b));
      EXPECT_EQ(a, timeless(report.at("variants").at(v).at("bounds").at(b))) << v << " " << b;
      json in_sweep = sweep.at("variants").at(v).at("bounds").at(b);
      EXPECT_TRUE(in_sweep.at("certify_seconds").is_null()) << v << " " << b;
      EXPECT_FALSE(in_sweep.contains("cells")) << v << " " << b;
      json without_cells = a;
      without_cells.erase("cells");
      EXPECT_EQ(without_cells, timeless(in_sweep)) << v << " " << b;
      EXPECT_TRUE(a.at("value").is_number() || a.at("vacuous").get<bool>()) << v << " " << b;
      ++compared;
    }
    for (const char* c : {"theorem1", "corollary1", "theorem2", "corollary2"}) {
      const json& a = analyze.at("variants").at(v).at("conditions").at(c);
      EXPECT_EQ(a, report.at("variants").at(v).at("conditions").at(c)) << v << " " << c;
      EXPECT_EQ(a, sweep.at("variants").at(v).at("conditions").at(c)) << v << " " << c;
      ++compared;
    }
    EXPECT_EQ(analyze.at("variants").at(v).at("neighbourhood"), sweep.at("variants").at(v).at("neighbourhood"));
  }
  EXPECT_EQ(compared, 24);

  const json simulate = read_json(dir + "/simulate.json").at("runs");
  ASSERT_FALSE(sweep.at("simulation").empty());
  for (const json& run : sweep.at("simulation")) {
    const json& m = run.at("metrics");
    ASSERT_TRUE(m.is_object()) << run.dump();
    EXPECT_EQ(m, simulated(report_all.at("simulation").at("runs"), run, tbeta).at("metrics")) << run.dump();
    EXPECT_EQ(m, simulated(simulate, run, tbeta).at("metrics")) << run.dump();
    EXPECT_TRUE(m.contains("theta_max_deg") && m.contains("tau_max_per_joint_Nm"));
  }
}

}  // namespace
}  // namespace cdcsynth::test
