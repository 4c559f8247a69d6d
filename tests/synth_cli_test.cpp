// synth through the command line: the written spec round-trips and `check` certifies it;
// an infeasible request exits 1 naming the blocking constraint; bad input exits 2.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

// The 1-DOF arm of synthesis_test.cpp (closed-form N, M), with a comment to keep.
std::string arm_spec(const std::string& dir) {
  const std::string path = dir + "/arm1.yaml";
  std::ofstream(path) << "# header comment: where the numbers come from\n"
                         "name: arm1\n"
                         "robot:\n"
                         "  kinematics: dh_standard\n"
                         "  gravity: [0, -9.81, 0]\n"
                         "  links:\n"
                         "    - {name: arm, a: 0.5, alpha: 0, d: 0, mass: 1, torque_limit: 50}\n"
                         "uncertainty: {mass: 0.2, payload: [0, 0]}\n"
                         "trajectory: {type: cycloidal, q_init: [0], q_final: [0], duration: 1s}\n"
                         "gains:            # the paper's proposed gains\n"
                         "  kv: 20\n"
                         "  kp: 100\n"
                         "  ks: 5\n"
                         "  ko: 10\n"
                         "  gamma: 0.1\n"
                         "  delta: 0.01\n"
                         "\n"
                         "# sampling comment\n"
                         "sampling: {talpha: 1ms, tbeta: [10ms], substeps: 4}\n"
                         "analysis: {seed: 1, budget: 400}\n";
  return path;
}

const std::string kFastSynth = " --search-budget 200 --quiet";

TEST(SynthCli, WrittenSpecRoundTripsAndCheckCertifiesIt) {
  const std::string dir = temp_dir("synth_cli_write");
  const std::string spec = arm_spec(dir);
  const RunResult r = run_cli("synth " + spec + " --vary ks,gamma,delta,ko --objective bound" + kFastSynth + " --json " + dir +
                              "/s.json --markdown " + dir + "/s.md --write-spec " + dir + "/out.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("SYNTHESIZED, CERTIFIED by"), std::string::npos) << r.out;  // proven upper bounds
  EXPECT_NE(r.out.find("within the guaranteed bound and the torque limits: yes"), std::string::npos) << r.out;
  {  // the report says what its N and M are: proven upper bounds here (it once called them sampled)
    std::ifstream md(dir + "/s.md");
    std::stringstream m;
    m << md.rdbuf();
    EXPECT_NE(m.str().find("N, M are proven upper bounds"), std::string::npos) << m.str();
    EXPECT_EQ(m.str().find("sampled lower bounds"), std::string::npos) << m.str();
  }
  std::ifstream jin(dir + "/s.json");
  const nlohmann::json j = nlohmann::json::parse(jin);
  EXPECT_TRUE(j["feasible"].get<bool>());
  const Spec out = load_spec(dir + "/out.yaml");
  EXPECT_EQ(out.gains.ks, j["gains"]["ks"].get<double>());
  EXPECT_EQ(out.gains.ko, j["gains"]["ko"].get<double>());
  EXPECT_EQ(out.gains.gamma, j["gains"]["gamma"].get<double>());
  EXPECT_EQ(out.gains.delta, j["gains"]["delta"].get<double>());
  EXPECT_EQ(out.gains.kv[0], 20.0);
  std::ifstream in(dir + "/out.yaml");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# header comment: where the numbers come from"), std::string::npos);
  EXPECT_NE(text.str().find("# sampling comment"), std::string::npos);
  const RunResult check = run_cli("check " + dir + "/out.yaml");
  EXPECT_EQ(check.exit_code, 0) << check.out;
}

TEST(SynthCli, InfeasibleExitsOneNamingTheBlockingConstraint) {
  const std::string spec = arm_spec(temp_dir("synth_cli_infeasible"));
  const RunResult r = run_cli("synth " + spec + " --vary gamma,delta,ko --objective ko --margin 0.02 --no-simulation" + kFastSynth);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("blocking: sampled-data margin"), std::string::npos) << r.out;
  // the least-violating candidate's bounds are the search's: said so
  EXPECT_NE(r.out.find("its sampled bounds (search budget): N = "), std::string::npos) << r.out;
}

// The verification proves no finite upper bound (one box per bound; the tight ball at gamma >= 0.1
// rad/s, 0.23 rad and more, is too wide for D to be proven positive definite on it): the answer
// names that, and the least-violating candidate's bounds are the verification's own, infinite,
// not the search's sampled ones (synthesis_verify.cpp, `!proven`).
TEST(SynthCli, NoProvenUpperBoundIsNamedAndItsBoundsAreTheVerifications) {
  const std::string dir = temp_dir("synth_cli_unproven");
  const RunResult r = run_cli("synth " + source_path("specs/paper3dof.yaml") +
                              " --lemma tight --payload 0:0 --tbeta 50ms --certify-budget 1 --budget 400 --margin 3"
                              " --range gamma=0.1:0.3 --objective ko --no-simulation --markdown " + dir + "/s.md" + kFastSynth);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("blocking: not certified: no upper bound of N, M was proven within the certification budget"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("its proven upper bounds (full budget; inf: none proven): N = [inf], M = [inf]"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("its sampled bounds"), std::string::npos) << r.out;
  std::ifstream md(dir + "/s.md");
  std::stringstream m;
  m << md.rdbuf();
  EXPECT_NE(m.str().find("Its proven upper bounds at the full budget"), std::string::npos) << m.str();
}

TEST(SynthCli, BadInputExitsTwo) {
  const std::string spec = arm_spec(temp_dir("synth_cli_bad"));
  for (const char* args : {"--objective fastest", "--vary kq", "--range gamma=1:0.1", "--margin 0",
                                  "--ko-factor 1", "--lemma loose", "--result lemma3"}) {
    const RunResult r = run_cli("synth " + spec + " " + args + kFastSynth);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace cdcsynth::test
