// synth --per-joint-gains on a 2-joint arm, and synth's nominal check when no set is found.
#include <gtest/gtest.h>

#include <fstream>

#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/studies/synthesis.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

SynthesisOptions quick() {
  SynthesisOptions o;
  o.vary.fill(false);
  for (Gain g : {Gain::Kv, Gain::Kp, Gain::Gamma, Gain::Delta, Gain::Ko}) o.vary[static_cast<int>(g)] = true;
  o.range[static_cast<int>(Gain::Kv)] = {5, 60};
  o.range[static_cast<int>(Gain::Kp)] = {20, 1000};
  o.objective = SynthObjective::Ko;
  o.results = {Result::Corollary1};
  o.tbeta = {0.02};
  o.search_budget = 300;
  o.final_budget = 600;
  o.grid_points = 24;
  o.local_evaluations = 30;
  o.threads = 2;
  o.certify = false;
  o.simulate = false;
  return o;
}

// planar2: the two joints carry different inertias, so per-joint gains have room. The per-joint
// stage starts at the best scalar set and keeps the best, so by the objective (k_o) it is at
// least as good; both answers are verified by a fresh analysis with the full budget.
TEST(SynthesisPerJoint, AtLeastAsGoodAsTheScalarSet) {
  Spec spec = load_spec(source_path("specs/planar2.yaml"));
  spec.uncertainty.payload_max = 0;  // with 0.5 kg the split M exceeds 1 for every candidate here
  const SynthesisResult scalar = synthesize(spec, quick());
  ASSERT_TRUE(scalar.feasible) << scalar.blocking;
  EXPECT_EQ(scalar.gains.kv[0], scalar.gains.kv[1]);
  SynthesisOptions o = quick();
  o.per_joint = true;
  const SynthesisResult pj = synthesize(spec, o);
  ASSERT_TRUE(pj.feasible) << pj.blocking;
  EXPECT_LE(pj.objective, scalar.objective * (1 + 1e-12)) << "per-joint k_o " << pj.objective << ", scalar " << scalar.objective;
  // The verification analysed exactly the reported per-joint gains.
  EXPECT_EQ(pj.verification.gains.kv, pj.gains.kv);
  EXPECT_EQ(pj.verification.gains.kp, pj.gains.kp);
  EXPECT_TRUE(pj.verification.runs[0].variants[0].conditions[1].certified());
  for (int i = 0; i < 2; ++i) {  // inside the ranges
    EXPECT_GE(pj.gains.kv[i], 5.0);
    EXPECT_LE(pj.gains.kp[i], 1000.0);
  }
  // Without kv or kp in --vary there is nothing to move per joint.
  SynthesisOptions bad = quick();
  bad.per_joint = true;
  bad.vary[static_cast<int>(Gain::Kv)] = bad.vary[static_cast<int>(Gain::Kp)] = false;
  EXPECT_THROW(synthesize(spec, bad), InputError);
}

// A 1-DOF point mass with a +-60 % mass error: M = 0.6/0.4 = 1.5 over the set, so Corollary 1
// fails for every gain set; at the nominal point D^ = D, delta D = 0: nothing fails there, and
// synth says so (the uncertainty, not the robot, is what blocks).
TEST(SynthesisPerJoint, InfeasibleSynthReportsTheNominalPoint) {
  const std::string dir = temp_dir("synth_nominal");
  const std::string path = dir + "/arm1.yaml";
  std::ofstream(path) << "name: arm1\nrobot:\n  gravity: [0, -9.81, 0]\n  links:\n"
                         "    - {name: arm, a: 0.5, mass: 1, torque_limit: 50}\n"
                         "uncertainty: {mass: 0.6, payload: [0, 0]}\n"
                         "trajectory: {type: cycloidal, q_init: [0], q_final: [0], duration: 1s}\n"
                         "gains: {kv: 20, kp: 100, ks: 5, ko: 10, gamma: 0.1, delta: 0.01}\n"
                         "sampling: {talpha: 1ms, tbeta: [10ms], substeps: 4}\nanalysis: {seed: 1, budget: 400}\n";
  SynthesisOptions o = quick();
  o.vary.fill(false);
  for (Gain g : {Gain::Gamma, Gain::Delta, Gain::Ko}) o.vary[static_cast<int>(g)] = true;
  o.tbeta.clear();
  const SynthesisResult r = synthesize(load_spec(path), o);
  EXPECT_FALSE(r.feasible);
  ASSERT_TRUE(r.nominal);
  EXPECT_TRUE(r.nominal->failures.empty());
  const VariantAnalysis& va = r.nominal->runs.at(0).analysis.runs.at(0).variants.at(0);
  EXPECT_LT(va.M.value, 1e-12);  // delta D = D^-1 D^ - I = 0 at the nominal mass (rounding aside)
  o.nominal = false;
  EXPECT_FALSE(synthesize(load_spec(path), o).nominal);
}

}  // namespace
}  // namespace cdcsynth::test
