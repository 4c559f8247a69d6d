// The gain conditions (39), (48), (60), (69) and their initial-condition requirements.
#include "cdcsynth/analysis/conditions.hpp"

#include <gtest/gtest.h>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/controller_kinds.hpp"

namespace cdcsynth {
namespace {

struct Fixture {
  ProposedGains g;
  LemmaConstants L;
  InitialState on_trajectory;
  Fixture() {
    g.kv = VecN::Constant(2, 20), g.kp = VecN::Constant(2, 100);
    g.ks = 100, g.ko = 10, g.gamma = 0.1, g.delta = 0.01;
    L = compute_lemma(g.kv, g.kp);
    on_trajectory = {VecN::Zero(2), VecN::Zero(2), VecN::Zero(2)};
  }
  std::array<GainCondition, 4> run(double N, double M, double Ni, double Mi, LemmaVariant v,
                                   const InitialState& st, double rho = 0) const {
    return gain_conditions(N, M, Ni, Mi, false, g, rho, v, neighbourhood(L, v, false, g.gamma),
                           neighbourhood(L, v, true, g.gamma), st);
  }
};

TEST(Conditions, Theorem1AndCorollary1Intervals) {
  const Fixture f;
  // N = 5: lower 5 * 1.1 = 5.5; M = 0.5: upper 100 * 0.11 / 0.5 = 22; corollary 5.5 / 0.5 = 11.
  const auto c = f.run(5, 0.5, 5, 0.5, LemmaVariant::Split, f.on_trajectory);
  EXPECT_NEAR(c[0].lower, 5.5, 1e-12);
  ASSERT_TRUE(c[0].upper);
  EXPECT_NEAR(*c[0].upper, 22.0, 1e-12);
  EXPECT_TRUE(c[0].feasible);
  EXPECT_TRUE(c[0].contains_ko);
  EXPECT_TRUE(c[0].certified());
  EXPECT_NEAR(c[1].lower, 11.0, 1e-12);
  EXPECT_FALSE(c[1].upper);
  EXPECT_TRUE(c[1].feasible);
  EXPECT_FALSE(c[1].contains_ko);  // k_o = 10 < 11
  EXPECT_NE(verdict(c[1], LemmaVariant::Split, 10).find("NOT certified"), std::string::npos);
  EXPECT_NE(verdict(c[0], LemmaVariant::Split, 10).find("certified: k_o = 10"), std::string::npos);
}

TEST(Conditions, EmptyIntervalsSayWhichSideFails) {
  const Fixture f;
  const auto c = f.run(50, 1.2, 80, 0.9, LemmaVariant::Tight, f.on_trajectory, 1.0);
  EXPECT_FALSE(c[0].feasible);  // 55 >= 99 * 0.11 / 1.2
  EXPECT_NE(c[0].empty_because.find("upper side"), std::string::npos);
  EXPECT_FALSE(c[1].feasible);  // M >= 1
  EXPECT_NE(c[1].empty_because.find("M < 1"), std::string::npos);
  EXPECT_TRUE(c[3].feasible);   // M_inf = 0.9 < 1: lower = 88 / 0.1 = 880
  EXPECT_NEAR(c[3].lower, 880, 1e-9);
  EXPECT_NEAR(*c[2].upper, 99 * 0.11 / 0.9, 1e-12);  // rho = 1 enters (k_s - rho)
}

TEST(Conditions, InitialConditionsOffTheTrajectory) {
  const Fixture f;
  InitialState off = f.on_trajectory;
  off.e[0] = 1e-4;
  off.s = off.edot + f.g.kv.cwiseProduct(off.e);  // s(0) = 0.002 <= gamma
  const auto paper = f.run(1, 0.1, 1, 0.1, LemmaVariant::Paper, off);
  EXPECT_TRUE(paper[0].initial_ok);
  const auto split = f.run(1, 0.1, 1, 0.1, LemmaVariant::Split, off);
  EXPECT_FALSE(split[0].initial_ok);  // xi(t0) != 0
  EXPECT_FALSE(split[0].certified());
  InitialState fast = f.on_trajectory;
  fast.edot[1] = 0.2;
  fast.s = fast.edot;  // ||s(0)|| = 0.2 > gamma
  EXPECT_FALSE(f.run(1, 0.1, 1, 0.1, LemmaVariant::Paper, fast)[0].initial_ok);
  fast.edot[1] = 0.09, fast.s = fast.edot;  // on the trajectory, s inside: fine for split
  EXPECT_TRUE(f.run(1, 0.1, 1, 0.1, LemmaVariant::Split, fast)[0].initial_ok);
}

// The one table of results and the one of controllers (issue 10, "Names"): every layer reads
// keys, labels, the norm family and the bounds of a result from them, so they must agree.
TEST(Conditions, ResultsAndControllersAreNamedOnceAndAgree) {
  const Fixture f;
  const auto c = f.run(5, 0.5, 5, 0.5, LemmaVariant::Split, f.on_trajectory);
  for (size_t i = 0; i < result_infos().size(); ++i) {
    const ResultInfo& r = result_infos()[i];
    EXPECT_EQ(static_cast<size_t>(r.result), i) << r.key;  // arrays of results are in enum order
    EXPECT_EQ(&result_info(r.result), &r);
    EXPECT_EQ(parse_result(r.key, "--result"), r.result);
    EXPECT_EQ(c[i].result, r.result);
    EXPECT_EQ(c[i].key, r.key);
    EXPECT_EQ(c[i].label, r.label);
    EXPECT_EQ(std::string(r.label).rfind(std::string(r.name) + " (", 0), 0u) << r.label;
    const ControllerInfo& ctrl = controller_info(r.controller);
    EXPECT_FALSE(ctrl.ctm || ctrl.combined) << r.key;
    EXPECT_EQ(ctrl.infinity_norm, r.infinity_norm) << r.key;
    EXPECT_EQ(r.n_bound, r.infinity_norm ? BoundKind::N_inf : BoundKind::N) << r.key;
    EXPECT_EQ(r.m_bound, r.infinity_norm ? BoundKind::M_inf : BoundKind::M) << r.key;
    for (const ControllerInfo& other : controller_kinds())
      EXPECT_EQ(certifies(r.result, other), !other.ctm && other.infinity_norm == r.infinity_norm)
          << r.key << " / " << other.name;
  }
  EXPECT_THROW(parse_result("lemma3", "--result"), InputError);
  EXPECT_EQ(result_keys(","), "theorem1,corollary1,theorem2,corollary2");
  for (const ControllerInfo& k : controller_kinds()) {
    EXPECT_EQ(controller_info(k.kind).name, k.name);
    EXPECT_EQ(&controller_info(k.name), &k);
  }
  // Table II's controllers run when nothing lists any; the proposed ones alone for a sweep.
  EXPECT_EQ(default_controllers(), (std::vector<std::string>{"ctm", "theorem1", "theorem2"}));
  EXPECT_EQ(default_controllers(true), (std::vector<std::string>{"theorem1", "theorem2"}));
}

}  // namespace
}  // namespace cdcsynth
