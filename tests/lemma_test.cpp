// Lemma constants against closed forms and computations written independently here:
// dense-grid suprema of closed-form exponentials, hand-worked epsilon, closed-form L1 norms.
#include "cdcsynth/analysis/lemma.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <functional>
#include <unsupported/Eigen/MatrixFunctions>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {
namespace {

VecN vec(std::initializer_list<double> v) {
  VecN out(static_cast<int>(v.size()));
  int i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

double norm2(const Eigen::Matrix2d& m) { return Eigen::JacobiSVD<Eigen::Matrix2d>(m).singularValues()(0); }

// sup over a dense grid on [0, tmax] followed by a golden-section polish around the best.
double dense_sup(const std::function<double(double)>& f, double tmax, double dt) {
  double best = f(0), tb = 0;
  for (double t = dt; t <= tmax; t += dt)
    if (f(t) > best) best = f(t), tb = t;
  double lo = std::max(0.0, tb - dt), hi = tb + dt;
  const double phi = 0.5 * (std::sqrt(5.0) - 1);
  for (int k = 0; k < 100; ++k) {
    const double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
    if (f(x1) > f(x2)) hi = x2; else lo = x1;
  }
  return std::max(best, f(0.5 * (lo + hi)));
}

TEST(Lemma, NormAndEigenvaluesOfOneJointAgainstClosedForm) {
  for (auto [kv, kp] : {std::pair{3.0, 2.0}, std::pair{20.0, 100.0}, std::pair{2.0, 101.0}}) {
    const LemmaConstants L = compute_lemma(vec({kv}), vec({kp}));
    const double F = 1 + kp * kp + kv * kv;
    EXPECT_NEAR(L.norm_A, std::sqrt(0.5 * (F + std::sqrt(F * F - 4 * kp * kp))), 1e-12 * F);
    const double disc = kv * kv - 4 * kp;
    const double decay = disc >= 0 ? 0.5 * (kv - std::sqrt(disc)) : 0.5 * kv;
    EXPECT_NEAR(L.decay_rate, decay, 1e-12);
    EXPECT_GT(L.kappa, 0);
    EXPECT_LT(L.kappa, L.decay_rate);
  }
}

TEST(Lemma, GrowthConstantDistinctEigenvalues) {
  // kv = 3, kp = 2: eigenvalues -1, -2; e^{At} = [[2e1-e2, e1-e2], [-2e1+2e2, -e1+2e2]].
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -2, -3;
  for (double kappa : {0.3, 0.7, 0.95}) {
    auto f = [&](double t) {
      const double e1 = std::exp(-t), e2 = std::exp(-2 * t);
      Eigen::Matrix2d E;
      E << 2 * e1 - e2, e1 - e2, -2 * e1 + 2 * e2, -e1 + 2 * e2;
      return norm2(E) * std::exp(kappa * t);
    };
    const double expected = dense_sup(f, 200.0, 1e-3);
    EXPECT_NEAR(growth_constant(A, kappa), expected, 2e-6 * expected) << "kappa " << kappa;
  }
}

TEST(Lemma, GrowthConstantRepeatedEigenvalueDefectiveA) {
  // kv = 20, kp = 100: a double eigenvalue -10 with one eigenvector (A is defective):
  // e^{At} = e^{-10t} [[1 + 10t, t], [-100t, 1 - 10t]].
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -100, -20;
  EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(A + 10 * Eigen::MatrixXd::Identity(2, 2)).rank(), 1);
  for (double kappa : {2.0, 7.3, 9.5}) {
    auto f = [&](double t) {
      Eigen::Matrix2d E;
      E << 1 + 10 * t, t, -100 * t, 1 - 10 * t;
      return norm2(std::exp(-10 * t) * E) * std::exp(kappa * t);
    };
    const double expected = dense_sup(f, 30.0, 1e-4);
    EXPECT_NEAR(growth_constant(A, kappa), expected, 2e-6 * expected) << "kappa " << kappa;
    const LemmaConstants L = compute_lemma(vec({20}), vec({100}), kappa);
    EXPECT_NEAR(L.g, expected, 2e-6 * expected);
    EXPECT_LE(L.g_attained, L.g);
  }
}

TEST(Lemma, GeneralAndBlockGrowthAgreeForThreeJoints) {
  const VecN kv = vec({20, 3, 2}), kp = vec({100, 2, 101});
  const LemmaConstants L = compute_lemma(kv, kp, 0.9);
  EXPECT_NEAR(growth_constant(state_matrix(kv, kp), 0.9), L.g, 2e-6 * L.g);
}

TEST(Lemma, EpsilonWorkedByHand) {
  // ||A|| = 2, kappa = 1, g = 3: mu = 2, eps = 2 * 3 * (2 / 9)^-2 = 121.5.
  EXPECT_NEAR(log10_epsilon(2.0, 1.0, 3.0), std::log10(121.5), 1e-13);
  // mu = 0.5, g = 2: eps = 2 * 1.5 * (0.5 / 3)^-0.5 = 3 sqrt(6).
  EXPECT_NEAR(log10_epsilon(1.0, 2.0, 2.0), std::log10(3 * std::sqrt(6.0)), 1e-13);
}

TEST(Lemma, PaperGainsGiveTheNotesNumbersAndKappaMinimisesEpsilon) {
  const LemmaConstants L = compute_lemma(vec({20, 20, 20}), vec({100, 100, 100}));
  EXPECT_NEAR(L.kappa, 7.3, 0.1);
  EXPECT_NEAR(L.g, 13.7, 0.2);
  EXPECT_NEAR(L.mu, 14, 0.3);
  EXPECT_NEAR(L.log10_epsilon, 17.8, 0.05);
  EXPECT_NEAR(L.alpha_star, L.mu / (1 + L.mu), 1e-15);
  EXPECT_NEAR(L.T, std::log(L.g / L.alpha_star) / L.kappa, 1e-12);
  for (double dk : {-0.2, 0.2}) {
    const LemmaConstants other = compute_lemma(L.kv, L.kp, L.kappa + dk);
    EXPECT_GT(other.log10_epsilon, L.log10_epsilon);
  }
}

TEST(Lemma, ImpulseResponseNormsCriticallyDamped) {
  // h_e = (1 - 10t) e^{-10t}, h_e' = (100t - 20) e^{-10t}:
  // int |h_e| = 0.2/e, 1 + int |h_e'| = 2 + 2 e^{-2}.
  // The integrals are proven upper bounds (docs/analysis.md, "Lemma integrals"): at or
  // above the closed forms, and within 1e-6 of them.
  const LemmaConstants L = compute_lemma(vec({20}), vec({100}));
  EXPECT_GE(L.L_e, 0.2 / std::exp(1.0));
  EXPECT_LE(L.L_e, 0.2 / std::exp(1.0) + 1e-6);
  EXPECT_GE(L.L_edot, 2 + 2 * std::exp(-2.0));
  EXPECT_LE(L.L_edot, 2 + 2 * std::exp(-2.0) + 1e-6);
  // epsilon_tight = 1 + int sqrt(h_e^2 + h_e'^2): Simpson on the closed forms.
  double integral = 0;
  const int m = 400000;
  const double T = 8.0, h = T / m;
  for (int k = 0; k <= m; ++k) {
    const double t = k * h, w = (k == 0 || k == m) ? 1 : (k % 2 ? 4 : 2);
    integral += w * std::exp(-10 * t) * std::hypot(1 - 10 * t, 100 * t - 20);
  }
  EXPECT_NEAR(L.epsilon_tight, 1 + integral * h / 3, 1e-6);
  EXPECT_GE(L.epsilon_tight, 1 + integral * h / 3 - 1e-12);  // Simpson's error is far below 1e-12 here
  EXPECT_NEAR(L.epsilon_tight, 2.277, 1e-3);
  // One joint: the infinity-norm forms equal the 2-norm ones for e and e'.
  EXPECT_NEAR(L.L_e_inf, L.L_e, 1e-12);
  EXPECT_NEAR(L.L_edot_inf, L.L_edot, 1e-12);
}

TEST(Lemma, ImpulseResponseNormsOverdamped) {
  // kv = 3, kp = 2: h_e = 2e^{-2t} - e^{-t}, int |h_e| = 1/2; h_e' = e^{-t} - 4e^{-2t},
  // int |h_e'| = 5/4.
  const LemmaConstants L = compute_lemma(vec({3}), vec({2}));
  EXPECT_GE(L.L_e, 0.5);
  EXPECT_LE(L.L_e, 0.5 + 1e-6);
  EXPECT_GE(L.L_edot, 2.25);
  EXPECT_LE(L.L_edot, 2.25 + 1e-6);
  // Mixed joints: the per-joint maxima, and the 2-norm integral of the max lies between.
  const LemmaConstants M = compute_lemma(vec({20, 3}), vec({100, 2}));
  EXPECT_GE(M.L_e_inf, 0.5);
  EXPECT_LE(M.L_e_inf, 0.5 + 1e-6);
  EXPECT_GE(M.L_e_joint[0], 0.2 / std::exp(1.0));
  EXPECT_LE(M.L_e_joint[0], 0.2 / std::exp(1.0) + 1e-6);
  EXPECT_GE(M.L_e, 0.5 - 1e-9);
  EXPECT_LE(M.L_e, 0.5 + 0.2 / std::exp(1.0) + 1e-6);
}

// The integrals are upper bounds at every resolution, not only at compute_lemma's fine one,
// and close in as the steps shrink. (The trapezoidal rule happens to pass these cases too:
// its error on these responses is positive, the kinks of |h| outweighing the concave
// arches; the bound's proof is in docs/analysis.md, "Lemma integrals".)
TEST(Lemma, ImpulseResponseBoundsHoldOnCoarseSteps) {
  {
    // kv = 1, kp = 100: h_e = R e^{-at} cos(wt + phi), a = 1/2, w^2 = kp - a^2,
    // tan phi = a/w, R = sqrt(1 + a^2/w^2). From its first zero t0 = (pi/2 - phi)/w the
    // arches form a geometric series: int |h_e| = R 2 w e^{-a t0} / (kp (1 - e^{-a pi/w})).
    const double kp = 100, a = 0.5, w = std::sqrt(kp - a * a), phi = std::atan(a / w);
    const double R = std::sqrt(1 + a * a / (w * w)), t0 = (M_PI / 2 - phi) / w;
    const double exact = R * 2 * w * std::exp(-a * t0) / (kp * (1 - std::exp(-a * M_PI / w)));
    double last = INFINITY;
    for (double per_radian : {4.0, 16.0, 64.0}) {
      const LemmaConstants L = impulse_norm_bounds(vec({1}), vec({kp}), per_radian);
      EXPECT_GE(L.L_e, exact) << per_radian;
      EXPECT_LT(L.L_e, last) << per_radian;
      last = L.L_e;
    }
    EXPECT_LT(last, exact * (1 + 1e-4));
  }
  const double Le = 0.2 / std::exp(1.0), Ledot = 2 + 2 * std::exp(-2.0);  // kv = 20, kp = 100
  double last_e = INFINITY, last_edot = INFINITY;
  for (double per_radian : {4.0, 16.0, 64.0, 256.0}) {
    const LemmaConstants L = impulse_norm_bounds(vec({20}), vec({100}), per_radian);
    EXPECT_GE(L.L_e, Le) << per_radian;
    EXPECT_GE(L.L_edot, Ledot) << per_radian;
    EXPECT_GE(L.L_e_inf, Le) << per_radian;
    EXPECT_LT(L.L_e, last_e);
    EXPECT_LT(L.L_edot, last_edot);
    last_e = L.L_e, last_edot = L.L_edot;
  }
  EXPECT_LT(last_e, Le * (1 + 1e-4));
  EXPECT_LT(last_edot, Ledot * (1 + 1e-4));
  // Two blocks of different speeds (the max over joints inside the 2-norm integral): above
  // the larger joint's integral (0.5 for kv = 3, kp = 2) and each joint's own.
  const LemmaConstants M = impulse_norm_bounds(vec({20, 3}), vec({100, 2}), 8.0);
  EXPECT_GE(M.L_e, 0.5);
  EXPECT_GE(M.L_e_joint[0], Le);
  EXPECT_GE(M.L_e_joint[1], 0.5);
  EXPECT_GE(M.L_edot_joint[1], 2.25);
}

TEST(Lemma, NeighbourhoodsOfTheThreeVariants) {
  const LemmaConstants L = compute_lemma(vec({20, 20}), vec({100, 100}));
  const double gamma = 0.1;
  const Neighbourhood split = neighbourhood(L, LemmaVariant::Split, false, gamma);
  VecN e = vec({L.L_e * gamma, 0}), ed = vec({0, 0});
  EXPECT_NEAR(split.ratio(e, ed), 1.0, 1e-12);
  e[0] *= 1.01;
  EXPECT_FALSE(split.contains(e, ed));
  const Neighbourhood tight = neighbourhood(L, LemmaVariant::Tight, false, gamma);
  e = vec({0.6, 0.8}) * (L.epsilon_tight * gamma * 0.5);
  ed = vec({0.6, 0.8}) * (L.epsilon_tight * gamma * std::sqrt(0.75));
  EXPECT_NEAR(tight.ratio(e, ed), 1.0, 1e-12);
  const Neighbourhood box = neighbourhood(L, LemmaVariant::Split, true, gamma);
  e = vec({L.L_e * gamma, -L.L_e * gamma}), ed = vec({L.L_edot * gamma, -L.L_edot * gamma});
  EXPECT_NEAR(box.ratio(e, ed), 1.0, 1e-9);  // the box corner is outside the 2-norm sets
  EXPECT_GT(split.ratio(e, ed), 1.4);
  const Neighbourhood paper = neighbourhood(L, LemmaVariant::Paper, false, gamma);
  EXPECT_NEAR(std::log10(paper.radius_state / gamma), L.log10_epsilon, 1e-12);
}

TEST(Lemma, BadGainsAndKappaAreInputErrors) {
  EXPECT_THROW(compute_lemma(vec({-1}), vec({100})), InputError);
  EXPECT_THROW(compute_lemma(vec({20}), vec({0})), InputError);
  EXPECT_THROW(compute_lemma(vec({20}), vec({100}), 10.0), InputError);  // kappa = decay
  EXPECT_THROW(compute_lemma(vec({20}), vec({100}), 0.0), InputError);
  EXPECT_THROW(parse_variant("loose"), InputError);
}

// The one table of lemma variants: every key parses back to its variant, in the enum's order,
// the keys the sweep, the report and the plots iterate are the table's, and only the paper's
// Lemma 2 is left out of the rigorous ones (its neighbourhood holds every configuration).
TEST(Lemma, VariantsAreNamedOnceInTheirTable) {
  const auto& table = lemma_variants();
  ASSERT_EQ(table.size(), 3u);
  const std::vector<std::string> keys{"paper", "tight", "split"};  // docs/json.md's keys
  for (size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(static_cast<size_t>(table[i].variant), i);
    EXPECT_EQ(table[i].key, keys[i]);
    EXPECT_EQ(to_string(table[i].variant), keys[i]);
    EXPECT_EQ(parse_variant(keys[i]), table[i].variant);
    EXPECT_EQ(&variant_info(table[i].variant), &table[i]);
    EXPECT_NE(std::string(table[i].label), "");
    EXPECT_EQ(table[i].rigorous, table[i].variant != LemmaVariant::Paper);
  }
  const std::vector<const char*> all = lemma_variant_keys();
  EXPECT_EQ(std::vector<std::string>(all.begin(), all.end()), keys);
  const std::vector<const char*> rigorous = lemma_variant_keys(true);
  EXPECT_EQ(std::vector<std::string>(rigorous.begin(), rigorous.end()), (std::vector<std::string>{"tight", "split"}));
  EXPECT_EQ(default_variants(), (std::vector<LemmaVariant>{LemmaVariant::Paper, LemmaVariant::Tight, LemmaVariant::Split}));
  try {
    variant_info("loose", "--lemma");
    FAIL() << "an unknown key must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("use paper, tight, split or all"), std::string::npos) << e.what();
  }
}

// compute_lemma keeps its last results (a pure function of K_v, K_p, kappa): a repeated call
// returns the same constants, a different kappa or gain is not served from the memory, and
// bad gains still throw after good ones were kept.
TEST(Lemma, RepeatedCallsReturnTheSameConstantsAndNeverAnotherKeys) {
  const LemmaConstants a = compute_lemma(vec({20, 30}), vec({100, 200}));
  const LemmaConstants b = compute_lemma(vec({20, 30}), vec({100, 200}));
  EXPECT_EQ(a.kappa, b.kappa);
  EXPECT_EQ(a.g, b.g);
  EXPECT_EQ(a.L_e, b.L_e);
  EXPECT_EQ(a.L_edot_joint, b.L_edot_joint);
  const LemmaConstants fixed = compute_lemma(vec({20, 30}), vec({100, 200}), 0.5 * a.kappa);
  EXPECT_EQ(fixed.kappa, 0.5 * a.kappa);
  EXPECT_FALSE(fixed.kappa_chosen);
  EXPECT_GT(fixed.log10_epsilon, a.log10_epsilon);  // a kappa off the optimum: a larger epsilon
  const LemmaConstants other = compute_lemma(vec({20, 31}), vec({100, 200}));
  EXPECT_EQ(other.kv[1], 31.0);
  EXPECT_NE(other.L_e_joint[1], a.L_e_joint[1]);
  EXPECT_THROW(compute_lemma(vec({20, -30}), vec({100, 200})), InputError);
}

}  // namespace
}  // namespace cdcsynth
