// Synthesis against closed forms: a 1-DOF arm whose N, M are known exactly, so the optimum
// of the ko objective is known; the inner (Delta, k_o) choice; infeasible cases.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cdcsynth/studies/synthesis.hpp"
#include "cdcsynth/io/errors.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

// One revolute joint about a horizontal axis, a 1 kg point mass at l = 0.5 m, held at q = 0
// (link horizontal: gravity's torque m g l cos q is largest), mass error +-b, no payload.
// With d the relative mass error, delta D = -d/(1+d), and (34) reduces to
//   n = (d/(1+d)) (K_v e' + K_p e + k_s s) + (g/l) (1/(1+d) - cos e),
// largest at d = -b with e, e', s at the corners of the split neighbourhood:
//   M = b/(1-b),  N(gamma) = M (K_v L_edot + K_p L_e + k_s) gamma + (g/l)(M + 1 - cos(L_e gamma)).
std::string arm_spec(const std::string& dir, double mass_error, double q_final = 0) {
  const std::string path = dir + "/arm1.yaml";
  std::ofstream(path) << "# 1-DOF arm, closed-form N and M (tests/synthesis_test.cpp)\n"
                         "name: arm1\n"
                         "robot:\n"
                         "  kinematics: dh_standard\n"
                         "  gravity: [0, -9.81, 0]\n"
                         "  links:\n"
                         "    - {name: arm, a: 0.5, alpha: 0, d: 0, mass: 1, torque_limit: 50}\n"
                         "uncertainty: {mass: " << mass_error << ", payload: [0, 0]}   # relative\n"
                         "trajectory: {type: cycloidal, q_init: [0], q_final: [" << q_final << "], duration: 1s}\n"
                         "gains: {kv: 20, kp: 100, ks: 5, ko: 10, gamma: 0.1, delta: 0.01}\n"
                         "sampling: {talpha: 1ms, tbeta: [10ms], substeps: 4}\n"
                         "analysis: {seed: 1, budget: 400}\n";
  return path;
}

struct ArmClosedForm {
  double b, M, Le, Ledot, P, g_over_l = 9.81 / 0.5;
  explicit ArmClosedForm(double mass_error, double ks) : b(mass_error), M(mass_error / (1 - mass_error)) {
    const LemmaConstants L = compute_lemma(VecN::Constant(1, 20.0), VecN::Constant(1, 100.0), 5.0);
    Le = L.L_e, Ledot = L.L_edot;
    P = 20 * Ledot + 100 * Le + ks;
  }
  double N(double gamma) const { return M * P * gamma + g_over_l * (M + 1 - std::cos(Le * gamma)); }
  // Corollary 1 with k_o = F b (gamma + Delta) and the smallest Delta the margin allows:
  // k_o*(gamma) = F b gamma K / (K - F b), b = N/(gamma (1-M)), K = m/T_alpha - k_s.
  double ko(double gamma, double F, double K) const {
    const double c = F * N(gamma) / (gamma * (1 - M));
    return c * gamma * K / (K - c);
  }
};

SynthesisOptions ko_options() {
  SynthesisOptions o;
  o.vary.fill(false);
  for (Gain g : {Gain::Gamma, Gain::Delta, Gain::Ko}) o.vary[static_cast<int>(g)] = true;
  o.objective = SynthObjective::Ko;
  o.results = {Result::Corollary1};
  o.search_budget = 300;
  o.round_digits = 0;
  o.threads = 1;
  o.certify = false;  // the closed form is of the sampled bounds (exact here); certified below
  return o;
}

TEST(Synthesis, BoundsOfTheOneDofArmMatchTheClosedForm) {
  const Spec spec = load_spec(arm_spec(temp_dir("synth_bounds"), 0.2));
  const ArmClosedForm cf(0.2, 5.0);
  for (double gamma : {0.02, 0.3, 2.0}) {
    RunInputs run = run_inputs(spec);
    run.gains.gamma = gamma;
    AnalysisOptions ao;
    ao.variants = {LemmaVariant::Split};
    const AnalysisResult a = run_analysis(run, ao);
    EXPECT_NEAR(a.runs[0].variants[0].N.value, cf.N(gamma), 1e-7 * cf.N(gamma)) << gamma;
    EXPECT_NEAR(a.runs[0].variants[0].M.value, cf.M, 1e-9) << gamma;
  }
}

TEST(Synthesis, FindsTheClosedFormOptimumOfKoOnTheOneDofArm) {
  const Spec spec = load_spec(arm_spec(temp_dir("synth_ko"), 0.2));
  const SynthesisOptions o = ko_options();
  const SynthesisResult r = synthesize(spec, o);
  ASSERT_TRUE(r.feasible) << r.blocking;
  EXPECT_FALSE(r.certified);  // sampled bounds only: never called certified
  EXPECT_TRUE(r.sampled_pass);
  EXPECT_EQ(r.result_key(), "corollary1");
  EXPECT_TRUE(r.result == Result::Corollary1);

  // The analytic optimum over gamma of k_o*(gamma), by golden section on the closed form.
  const ArmClosedForm cf(0.2, 5.0);
  const double K = o.margin / spec.sampling.talpha - spec.gains.ks;
  double lo = o.range[static_cast<int>(Gain::Gamma)].lo, hi = o.range[static_cast<int>(Gain::Gamma)].hi;
  for (int i = 0; i < 200; ++i) {
    const double a = lo + 0.381966 * (hi - lo), b = lo + 0.618034 * (hi - lo);
    if (cf.ko(a, o.ko_factor, K) < cf.ko(b, o.ko_factor, K)) hi = b;
    else lo = a;
  }
  const double gamma_opt = 0.5 * (lo + hi), ko_opt = cf.ko(gamma_opt, o.ko_factor, K);
  EXPECT_NEAR(r.gains.ko, ko_opt, 1e-4 * ko_opt) << "gamma found " << r.gains.gamma << ", optimum " << gamma_opt;
  // The returned set sits on the margin and just above the corollary's lower side.
  EXPECT_NEAR((r.gains.ks + r.gains.ko / r.gains.delta) * spec.sampling.talpha, o.margin, 1e-9);
  EXPECT_NEAR(r.gains.ko, o.ko_factor * r.verification.runs[0].variants[0].conditions[1].lower, 1e-9 * r.gains.ko);
  EXPECT_NEAR(r.N[0], cf.N(r.gains.gamma), 1e-7 * r.N[0]);
}

// With certification (the default) the answer rests on proven upper bounds: N, M reported
// are >= the sampled ones, k_o is chosen above the certified lower side, and `check` on the
// spec synth wrote exits 0 (certified) through the command line. The arm moves (q 0 -> 0.8
// rad), so the proven N is strictly above the sampled one (gap 0.9 %): gains chosen from the
// sampled bounds would not pass check.
TEST(Synthesis, CertifiedAnswerPassesCheckOnTheWrittenSpec) {
  const std::string dir = temp_dir("synth_certified");
  const std::string spec = arm_spec(dir, 0.2, 0.8), out = dir + "/synth.yaml";
  const SynthesisOptions o = [] {
    SynthesisOptions x = ko_options();
    x.certify = true;
    x.simulate = false;
    return x;
  }();
  const SynthesisResult r = synthesize(load_spec(spec), o);
  ASSERT_TRUE(r.feasible) << r.blocking;
  EXPECT_TRUE(r.certified);
  const VariantAnalysis& v = r.verification.runs[0].variants[0];
  EXPECT_EQ(r.N[0], v.N.upper);
  EXPECT_GT(v.N.upper, v.N.value);  // the proven bound is above the sampled one here
  EXPECT_GE(r.M[0], 0.2 / (1 - 0.2) * (1 - 1e-12));  // M = b / (1 - b) exactly
  EXPECT_GT(r.gains.ko, r.verification.runs[0].variants[0].certified_conditions[1].lower);

  const RunResult s = run_cli("synth " + spec + " --vary gamma,delta,ko --objective ko --result corollary1"
                              " --search-budget 300 --digits 0 --no-simulation --quiet --write-spec " + out);
  ASSERT_EQ(s.exit_code, 0) << s.out;
  EXPECT_NE(s.out.find("CERTIFIED by Corollary 1"), std::string::npos) << s.out;
  const RunResult c = run_cli("check " + out + " --lemma split");
  EXPECT_EQ(c.exit_code, 0) << c.out;
  // With --no-certify the same synthesis is not called certified, and check (which then
  // proves nothing either) does not pass it.
  const RunResult ns = run_cli("synth " + spec + " --vary gamma,delta,ko --objective ko --result corollary1"
                               " --search-budget 300 --digits 0 --no-simulation --quiet --no-certify");
  EXPECT_NE(ns.out.find("NOT certified"), std::string::npos) << ns.out;
}

TEST(Synthesis, InnerChoiceIsTheClosedForm) {
  InnerProblem p;
  p.gamma = 0.5, p.ks = 100, p.talpha = 1e-3, p.margin = 1, p.ko_factor = 1.01, p.delta_range = {1e-4, 10};
  const ResultBounds b{{20.0, 30.0}, {0.5, 0.4}};  // two T_beta: the worse one governs
  const InnerChoice c = choose_delta_ko(p, b);
  const double bb = 30.0 / (0.5 * 0.6), cc = 1.01 * bb, K = 900;  // max over T_beta of N/(gamma(1-M))
  ASSERT_TRUE(c.feasible) << c.blocking;
  EXPECT_NEAR(c.delta, cc * 0.5 / (K - cc), 1e-12);
  EXPECT_NEAR(c.ko, cc * (0.5 + c.delta), 1e-9);
  EXPECT_NEAR(c.margin_value, 1.0, 1e-12);
  // Theorem 1: the interval (b, u)(gamma + Delta), u = (k_s - rho)/M, must hold F b < u.
  p.theorem = true;
  const InnerChoice t = choose_delta_ko(p, ResultBounds{{20.0}, {0.5}});
  ASSERT_TRUE(t.feasible) << t.blocking;
  ASSERT_TRUE(t.ko_upper.has_value());
  EXPECT_NEAR(*t.ko_upper / t.ko_lower, (100 / 0.5) / (20 / 0.5), 1e-12);
  const InnerChoice empty = choose_delta_ko(p, ResultBounds{{60.0}, {0.9}});  // b = 120 > u = 111
  EXPECT_FALSE(empty.feasible);
  EXPECT_NE(empty.blocking.find("interval is empty"), std::string::npos) << empty.blocking;
  // A given k_o: the smallest Delta the margin allows is k_o / K.
  p.theorem = false;
  p.fixed_ko = 5000.0;
  const InnerChoice fixed = choose_delta_ko(p, ResultBounds{{20.0}, {0.5}});
  ASSERT_TRUE(fixed.feasible) << fixed.blocking;
  EXPECT_NEAR(fixed.delta, 5000.0 / 900, 1e-12);
}

TEST(Synthesis, NoFeasibleSetNamesTheBlockingConstraint) {
  const Spec spec = load_spec(arm_spec(temp_dir("synth_infeasible"), 0.2));
  SynthesisOptions o = ko_options();
  o.margin = 0.02;  // K = 20 - 5 = 15 1/s < F N/(gamma(1-M)) for every gamma in range
  const SynthesisResult r = synthesize(spec, o);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.blocking.find("sampled-data margin"), std::string::npos) << r.blocking;
  EXPECT_NE(r.blocking.find("x the limit"), std::string::npos) << r.blocking;

  const Spec heavy = load_spec(arm_spec(temp_dir("synth_heavy"), 0.6));  // M = 1.5
  const SynthesisResult h = synthesize(heavy, ko_options());
  EXPECT_FALSE(h.feasible);
  EXPECT_NE(h.blocking.find("needs M < 1"), std::string::npos) << h.blocking;
}

TEST(Synthesis, RejectsRangesTheMarginCannotMeet) {
  const Spec spec = load_spec(arm_spec(temp_dir("synth_ranges"), 0.2));
  SynthesisOptions o = ko_options();
  o.vary[static_cast<int>(Gain::Ks)] = true;
  o.range[static_cast<int>(Gain::Ks)] = {1, 2000};  // k_s T_alpha >= 1
  EXPECT_THROW(synthesize(spec, o), InputError);
  o.range[static_cast<int>(Gain::Ks)] = {10, 1};
  EXPECT_THROW(synthesize(spec, o), InputError);
}

}  // namespace
}  // namespace cdcsynth::test
