// analyze and check through the command line: exit codes, JSON keys, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

const std::string kFast = " --budget 400 --tbeta 50ms";
// The certification stopped by its box budget (not the clock), so that it is deterministic.
const std::string kBoxes = " --certify-budget 3000 --certify-seconds 1000";

// The JSON of the bounds without their wall times (the only numbers that may differ).
std::string without_times(nlohmann::json bounds) {
  for (auto& [v, kinds] : bounds.items())
    for (auto& [k, b] : kinds.items()) b.erase("certify_seconds");
  return bounds.dump();
}

TEST(AnalysisCli, AnalyzeWritesTheIssueKeysAndIsDeterministic) {
  const std::string dir = temp_dir("analyze_json");
  const std::string spec = source_path("specs/planar2.yaml");
  const RunResult a = run_cli("analyze " + spec + kFast + kBoxes + " --seed 7 --json " + dir + "/a.json");
  ASSERT_EQ(a.exit_code, 0) << a.out;
  EXPECT_NE(a.out.find("LOWER bounds"), std::string::npos);
  EXPECT_NE(a.out.find("proven UPPER bounds"), std::string::npos);
  EXPECT_NE(a.out.find("CERTIFIED intervals from the upper bounds"), std::string::npos);
  EXPECT_NE(a.out.find("SAMPLED intervals from the lower bounds"), std::string::npos);
  EXPECT_NE(a.out.find("epsilon (17) = 10^"), std::string::npos);
  const nlohmann::json j = read_json(dir + "/a.json");
  for (const char* k : {"norm_A", "kappa", "g", "log10_epsilon", "epsilon_tight", "L_e", "L_edot"})
    EXPECT_TRUE(j["lemma"].contains(k)) << k;
  for (const char* v : {"paper", "tight", "split"}) {
    for (const char* b : {"N", "M", "N_inf", "M_inf"}) {
      EXPECT_TRUE(j["bounds"][v][b].contains("value")) << v << b;
      EXPECT_TRUE(j["bounds"][v][b].contains("argmax")) << v << b;
      for (const char* f : {"lower", "upper", "gap", "boxes", "certify_seconds", "status"})
        EXPECT_TRUE(j["bounds"][v][b].contains(f)) << v << b << f;
      // A proven upper bound is never below the attained lower bound.
      if (j["bounds"][v][b]["upper"].is_number()) {
        EXPECT_GE(j["bounds"][v][b]["upper"].get<double>(), j["bounds"][v][b]["lower"].get<double>()) << v << b;
      }
    }
    for (const char* c : {"theorem1", "corollary1", "theorem2", "corollary2"})
      for (const char* f : {"lower", "upper", "feasible", "contains_ko"})
        EXPECT_TRUE(j["conditions"][v][c].contains(f)) << v << c << f;
    EXPECT_TRUE(j["conditions"][v]["corollary1"]["upper"].is_null());
  }
  const RunResult b = run_cli("analyze " + spec + kFast + kBoxes + " --seed 7 --json " + dir + "/b.json");
  ASSERT_EQ(b.exit_code, 0);
  const nlohmann::json k = read_json(dir + "/b.json");
  EXPECT_EQ(without_times(j["bounds"]), without_times(k["bounds"]));
  EXPECT_EQ(j["conditions"].dump(), k["conditions"].dump());
}

TEST(AnalysisCli, CheckExitCodes) {
  const std::string spec = source_path("specs/planar2.yaml");
  // (k_o = 1 fails with any bounds: a small certification budget keeps the test quick.)
  const RunResult no = run_cli("check " + spec + kFast + " --lemma split --ko 1 --certify-budget 4000");
  EXPECT_EQ(no.exit_code, 1) << no.out;
  EXPECT_NE(no.out.find("Nearest fix"), std::string::npos);
  // A tiny payload range and 1 % errors: Corollary 1 (split) certifies a large k_o.
  const RunResult yes = run_cli("check " + spec + kFast + " --lemma split --payload 0:0 --ko 2000");
  EXPECT_EQ(yes.exit_code, 0) << yes.out;
  EXPECT_NE(yes.out.find("CERTIFIED (with proven upper bounds"), std::string::npos) << yes.out;
  // Without upper bounds nothing is certified, even where the sampled bounds pass.
  const RunResult sampled = run_cli("check " + spec + kFast + " --lemma split --payload 0:0 --ko 2000 --no-certify");
  EXPECT_EQ(sampled.exit_code, 1) << sampled.out;
  EXPECT_EQ(sampled.out.rfind("cdcsynth check " + spec + "\n", 0), 0u) << sampled.out;  // its own name
  EXPECT_NE(sampled.out.find("no upper bounds were computed (--no-certify); the sampled bounds pass"),
            std::string::npos) << sampled.out;
}

TEST(AnalysisCli, BadInputExitsTwoWithWhatIsAllowed) {
  const std::string spec = source_path("specs/planar2.yaml") + " --budget 400";
  struct Case { std::string args, message; };
  for (const Case& c : {Case{"--kv -1", "Hurwitz"}, Case{"--gamma 0", "gamma"}, Case{"--delta -0.1", "delta"},
                        Case{"--tbeta 1.5ms", "multiple of T_alpha"}, Case{"--kappa 50", "decay rate"},
                        Case{"--payload 1:0", "min <= max"}, Case{"--lemma loose", "paper, tight, split"},
                        Case{"--tol 0", "--tol"}, Case{"--certify-budget 0", "--certify-budget"}}) {
    const std::string tbeta = c.args.find("--tbeta") == std::string::npos ? " --tbeta 50ms " : " ";
    const RunResult r = run_cli("check " + spec + tbeta + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
}

}  // namespace

// --summary (issue 12 §7): the verdicts, bounds and nearest fix in under 20 lines, for any
// robot; check keeps its exit codes.
TEST(AnalysisCli, SummaryIsShortAndKeepsTheExitCodes) {
  auto lines = [](const std::string& s) { return std::count(s.begin(), s.end(), '\n'); };
  const std::string puma = source_path("specs/puma560.yaml");
  const RunResult a = run_cli("analyze " + puma + " --budget 200 --no-certify --summary");
  ASSERT_EQ(a.exit_code, 0) << a.out;
  EXPECT_LT(lines(a.out), 20) << a.out;
  EXPECT_EQ(a.out.rfind("cdcsynth analyze " + puma + " (summary", 0), 0u) << a.out;
  for (const char* v : {"paper", "tight", "split"}) EXPECT_NE(a.out.find("  " + std::string(v) + " "), std::string::npos) << v;
  EXPECT_NE(a.out.find("Nearest fix: "), std::string::npos) << a.out;
  const RunResult c = run_cli("check " + puma + " --budget 200 --no-certify --summary --tbeta 10ms,50ms");
  EXPECT_EQ(c.exit_code, 1) << c.out;
  EXPECT_LT(lines(c.out), 20) << c.out;
  EXPECT_NE(c.out.find("T_beta = 50 ms"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("NOT CERTIFIED."), std::string::npos) << c.out;
}

}  // namespace cdcsynth::test

namespace {

// Weak damping (K_v = 0.5, K_p = 100) puts the paper's epsilon of (17) beyond 10^308: its
// neighbourhood's radius overflows, N is infinite (vacuous), and check must still answer
// (exit 1, not a crash: this used to segfault in the local search).
TEST(AnalysisCli, OverflowingEpsilonGivesAnInfiniteVacuousBound) {
  const std::string dir = cdcsynth::test::temp_dir("analysis_overflow");
  const auto r = cdcsynth::test::run_cli("check " + cdcsynth::test::source_path("specs/planar2.yaml") +
                                         " --kv 0.5 --kp 100 --budget 200 --certify-budget 2000 --json " + dir + "/o.json");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("10^408.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("inf (vacuous)"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir + "/o.json"));
  EXPECT_TRUE(j["bounds"]["paper"]["N"]["value"].is_null());
  EXPECT_TRUE(j["bounds"]["paper"]["N"]["vacuous"].get<bool>());
  EXPECT_TRUE(j["bounds"]["split"]["N"]["value"].is_number());
}

}  // namespace
