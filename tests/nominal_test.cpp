// The bounds at the nominal point (analysis/nominal.hpp): a closed form, a spec where a
// condition is already empty there (and why that is proven), one where none is, and the
// command line's printout and JSON.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cdcsynth/analysis/disturbance.hpp"
#include "cdcsynth/analysis/nominal.hpp"
#include "../src/analysis/disturbance_evaluator.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

// planar2 (two uniform rods) with a large gamma: the split neighbourhood's ||e|| <= L_e gamma
// reaches far from the held sample, so D(q) and D^(qbar_d) differ by more than a factor 2
// and the split M exceeds 1 with the nominal robot itself.
std::string failing_spec(const std::string& dir, const std::string& extra_robot = "") {
  const std::string path = dir + "/planar2-wide.yaml";
  std::ofstream(path) << "name: planar2-wide\n"
                         "robot:\n"
                         "  kinematics: dh_standard\n"
                         "  gravity: [0, -9.81, 0]\n"
                      << extra_robot
                      << "  links:\n"
                         "    - {name: link1, a: 0.5, mass: 1.0, com: [-0.25, 0, 0], inertia: [0, 0.0208333, 0.0208333, 0, 0, 0]}\n"
                         "    - {name: link2, a: 0.5, mass: 1.0, com: [-0.25, 0, 0], inertia: [0, 0.0208333, 0.0208333, 0, 0, 0]}\n"
                         "uncertainty: {mass: 0.05, length: 0.01, inertia: 0.05, payload: [0, 0.5]}\n"
                         "trajectory: {type: cycloidal, q_init: [0, 0], q_final: [0.5, 0.5], duration: 2s}\n"
                         "gains: {kv: 20, kp: 100, ks: 100, ko: 10, gamma: 20, delta: 0.01}\n"
                         "sampling: {talpha: 1ms, tbeta: [50ms]}\n";
  return path;
}

AnalysisOptions fast(LemmaVariant v = LemmaVariant::Split) {
  AnalysisOptions o;
  o.budget = 600;
  o.variants = {v};
  return o;
}

TEST(Nominal, UncertaintyIsTheSetShrunkToItsNominalPoint) {
  const Spec spec = load_spec(source_path("specs/planar2.yaml"));
  ASSERT_GT(spec.uncertainty.size(), 0);
  const UncertaintySet n = nominal_uncertainty(spec.uncertainty);
  EXPECT_EQ(n.size(), 0);
  EXPECT_EQ(n.payload_min, spec.uncertainty.payload_min);
  EXPECT_EQ(n.payload_max, spec.uncertainty.payload_min);
}

// A point mass m at distance l with a payload p at the same point: D = (m + p) l^2 in every
// configuration and D^ = m l^2, so dD = m/(m + p) - 1 exactly and M = p/(m + p). The
// nominal payload is the range's lower end: with [0.5, 2] kg, M = 0.5/1.5 (not 0, not 2/3).
TEST(Nominal, PendulumClosedFormAtTheRangesLowerEnd) {
  Spec spec = point_mass_pendulum(1.0, 0.5, 2.0);
  spec.uncertainty.payload_min = 0.5;
  const NominalCheck n = nominal_check(run_inputs(spec), fast());
  ASSERT_EQ(n.runs.size(), 1u);
  EXPECT_EQ(n.payload, 0.5);
  const VariantAnalysis& va = n.runs[0].analysis.runs.at(0).variants.at(0);
  EXPECT_NEAR(va.M.value, 0.5 / 1.5, 1e-12);
  EXPECT_NEAR(va.M_inf.value, 0.5 / 1.5, 1e-12);
  EXPECT_TRUE(n.failures.empty());  // M < 1: nothing is ruled out at the nominal point
  EXPECT_FALSE(n.none_possible);
  EXPECT_TRUE(n.what_if.empty());   // computed only for failures
}

TEST(Nominal, NothingFailsOnPlanar2AsShipped) {
  const Spec spec = load_spec(source_path("specs/planar2.yaml"));
  const NominalCheck n = nominal_check(run_inputs(spec), fast());
  EXPECT_TRUE(n.failures.empty());
  const VariantAnalysis& va = n.runs[0].analysis.runs.at(0).variants.at(0);
  EXPECT_LT(va.M.value, 1.0);
}

// The failure is proven: the M the nominal check reports is attained at a point of the FULL
// uncertainty set (relative errors 0, payload 0), evaluated here on the full problem.
TEST(Nominal, FailureIsAttainedInTheFullSetAndChangesAreComputed) {
  const std::string dir = temp_dir("nominal_fail");
  const Spec spec = load_spec(failing_spec(dir));
  const NominalCheck n = nominal_check(run_inputs(spec), fast());
  const VariantAnalysis& va = n.runs.at(0).analysis.runs.at(0).variants.at(0);
  ASSERT_GE(va.M.value, 1.0) << "the test spec no longer fails; widen gamma";
  bool corollary1 = false;
  for (const NominalFailure& f : n.failures) corollary1 |= f.result == Result::Corollary1 && f.variant == LemmaVariant::Split;
  EXPECT_TRUE(corollary1);

  const DisturbanceProblem full = make_disturbance_problem(run_inputs(spec), spec.gains, spec.sampling.tbeta[0]);
  ASSERT_GT(full.p, 0);
  const BoundArgmax& a = va.M.argmax;
  std::vector<double> x{a.t};
  for (const VecN* v : {&a.e, &a.edot, &a.s})
    for (int i = 0; i < v->size(); ++i) x.push_back((*v)[i]);
  for (int k = 0; k < full.p; ++k) x.push_back(0.0);  // the nominal point of the set
  x.push_back(0.0);                                    // payload 0 kg, inside [0, 0.5]
  DisturbanceEvaluator ev(full);
  EXPECT_NEAR(ev.evaluate(x.data(), a.sample, false).norm_dD, va.M.value, 1e-12 * va.M.value);
  // ... and inside the split neighbourhood and the s-ball of the full analysis.
  EXPECT_LE(va.ball.ratio(a.e, a.edot), 1.0 + 1e-12);

  // The changes: gamma / 10 (a subset of the set: its true maximum is no larger; the sampled
  // value is far smaller here) and T_beta = 5 ms; no armature, so no armature change.
  ASSERT_EQ(n.what_if.size(), 2u);
  EXPECT_EQ(n.what_if[0].gamma, 2.0);
  EXPECT_DOUBLE_EQ(n.what_if[1].tbeta, 0.005);
  const VariantAnalysis& small_gamma = n.what_if[0].analysis.runs.at(0).variants.at(0);
  EXPECT_LT(small_gamma.M.value, va.M.value);
  EXPECT_EQ(deciding_value(va, Result::Corollary1, spec.gains, 0).value, va.M.value);
}

// With an armature the change "without the armature" is the nominal check of the same spec
// with armature 0 (same seed and budget: the same numbers).
TEST(Nominal, ArmatureChangeIsTheSpecWithoutIt) {
  const std::string dir = temp_dir("nominal_armature");
  const Spec with = load_spec(failing_spec(dir, "  drive_train: {armature: 0.05}\n"));
  const NominalCheck n = nominal_check(run_inputs(with), fast());
  ASSERT_FALSE(n.failures.empty());
  ASSERT_EQ(n.what_if.size(), 3u);
  EXPECT_EQ(n.what_if[2].what, "without the armature");
  EXPECT_FALSE(n.what_if[2].armature);
  Spec without = with;
  for (Body& b : without.robot.bodies) b.armature = 0;
  NominalOptions plain;
  plain.what_if = false;
  const NominalCheck m = nominal_check(run_inputs(without), fast(), plain);
  EXPECT_EQ(n.what_if[2].analysis.runs.at(0).variants.at(0).M.value, m.runs[0].analysis.runs.at(0).variants.at(0).M.value);
  // The armature adds a constant to D's diagonal, so D varies relatively less: M is smaller with it.
  EXPECT_LT(n.runs[0].analysis.runs.at(0).variants.at(0).M.value, m.runs[0].analysis.runs.at(0).variants.at(0).M.value);
}

TEST(Nominal, CheckPrintsTheProofAndWritesIt) {
  const std::string dir = temp_dir("nominal_cli");
  const std::string spec = failing_spec(dir);
  const RunResult r = run_cli("check " + spec + " --budget 600 --lemma split --certify-budget 200 --json " + dir + "/c.json");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("At the nominal point"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Corollary 1 (48), split holds for no k_o and no k_s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("at gamma = 2 rad/s"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir + "/c.json"));
  ASSERT_TRUE(j.contains("nominal")) << j.dump();
  const nlohmann::json& nj = j.at("nominal");
  EXPECT_EQ(nj.at("payload_kg"), 0.0);
  bool found = false;
  for (const auto& f : nj.at("failures")) found |= f.at("result") == "corollary1" && f.at("variant") == "split";
  EXPECT_TRUE(found) << nj.dump();
  EXPECT_GE(nj.at("runs")[0].at("variants").at("split").at("bounds").at("M").get<double>(), 1.0);
  EXPECT_EQ(nj.at("what_if").size(), 2u);

  const RunResult s = run_cli("analyze " + spec + " --budget 600 --lemma split --no-certify --summary");
  EXPECT_EQ(s.exit_code, 0) << s.out;
  EXPECT_NE(s.out.find("PROVEN impossible: Theorem 1 (39), split at T_beta = 50 ms; Corollary 1 (48), split at T_beta = 50 ms"), std::string::npos) << s.out;

  // Not certified for k_o alone (planar2 at k_o = 1): nothing is empty at the nominal point.
  const RunResult p = run_cli("check " + source_path("specs/planar2.yaml") +
                              " --budget 400 --tbeta 50ms --lemma split --ko 1 --no-certify");
  EXPECT_EQ(p.exit_code, 1) << p.out;
  EXPECT_NE(p.out.find("no interval is empty at the nominal point"), std::string::npos) << p.out;
  const RunResult q = run_cli("check " + source_path("specs/planar2.yaml") +
                              " --budget 400 --tbeta 50ms --lemma split --ko 1 --no-certify --no-nominal");
  EXPECT_EQ(q.out.find("nominal point"), std::string::npos) << q.out;
}

// The nearest fix names only results of the controllers the spec runs: Theorem 1 (39) and
// Corollary 1 (48) certify theorem1, (60) and (69) theorem2 (issue 12: a theorem1 refusal
// cited Theorem 2).
TEST(NearestFix, CitesTheSpecsControllerFamilyOnly) {
  Spec spec = load_spec(source_path("specs/planar2.yaml"));
  spec.gains.ko = 1;  // far too small: every result refuses, the fix is to raise k_o
  AnalysisOptions o = fast();
  o.tbeta = {0.05};
  auto fix = [&](std::vector<std::string> controllers) {
    spec.controllers = std::move(controllers);
    return check_outcome(run_analysis(run_inputs(spec), o)).nearest_fix;
  };
  const std::string one = fix({"ctm", "theorem1"}), two = fix({"theorem2-combined"});
  EXPECT_NE(one.find(" 1 ("), std::string::npos) << one;
  EXPECT_EQ(one.find(" 2 ("), std::string::npos) << one;
  EXPECT_NE(two.find(" 2 ("), std::string::npos) << two;
  EXPECT_EQ(two.find(" 1 ("), std::string::npos) << two;
  EXPECT_TRUE(result_in_family(Result::Corollary2, {"ctm"}));  // no proposed controller: no filter
  EXPECT_FALSE(result_in_family(Result::Corollary2, {"theorem1-combined"}));
}

}  // namespace
}  // namespace cdcsynth::test
