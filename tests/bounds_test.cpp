// Disturbance (34)-(35) and the bounds N, M, N_inf, M_inf: the allocation-free perturbation
// against perturbed() + build_model(), (34) against a direct computation, and a 1-DOF
// pendulum with an unknown payload where the maxima are known analytically.
#include "cdcsynth/analysis/bounds.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "../src/analysis/disturbance_evaluator.hpp"
#include "../src/analysis/local_search.hpp"
#include "../src/analysis/quasi_random.hpp"
#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/io/errors.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

using test::kPi;

// A point mass m at distance l on a joint with a horizontal axis; hanging at q = -pi/2.
// With no parameter error and a payload p in [0, P] at the tip, D = (m + p) l^2,
// h = (m + p) g l cos q, so at the rest point q_d = -pi/2 (q''_d = 0, h^_d = 0):
//   n = c (K_v e' + K_p e + k_s s) - (g/l) sin e,  c = p / (m + p),  dD = -c.
Spec pendulum(double m, double l, double P) { return test::point_mass_pendulum(m, l, P); }

BoundTask task(const DisturbanceProblem& pr, const LemmaConstants& L, LemmaVariant v, BoundKind k,
               long budget) {
  BoundTask t;
  t.problem = &pr;
  t.kind = k;
  t.gamma = 0.1;
  t.neighbourhood = neighbourhood(L, v, k == BoundKind::N_inf || k == BoundKind::M_inf, 0.1);
  t.budget = budget;
  return t;
}

TEST(Bounds, PendulumSplitMaximaAreFoundAndNeverExceeded) {
  const double m = 1, l = 1, P = 1, g = 9.81, cmax = P / (m + P);
  const Spec spec = pendulum(m, l, P);
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  const double a = L.L_e * 0.1, b = L.L_edot * 0.1;
  // K_p c_max > g/l: n increases with e, so the maximum is at the corner (a, b, gamma, P).
  const double N_exact = cmax * (20 * b + 100 * a + 100 * 0.1) - g / l * std::sin(a);
  for (BoundKind k : {BoundKind::N, BoundKind::N_inf}) {
    const BoundResult r = compute_bound(task(pr, L, LemmaVariant::Split, k, 3000));
    EXPECT_NEAR(r.value, N_exact, 1e-6 * N_exact) << to_string(k);
    EXPECT_LE(r.value, N_exact * (1 + 1e-12));
    EXPECT_LE(r.sampled, N_exact * (1 + 1e-12));
    EXPECT_LE(std::fabs(r.argmax.e[0]), a * (1 + 1e-12));
    EXPECT_NEAR(r.argmax.payload, P, 1e-6);
  }
  for (BoundKind k : {BoundKind::M, BoundKind::M_inf}) {
    const BoundResult r = compute_bound(task(pr, L, LemmaVariant::Split, k, 1000));
    EXPECT_NEAR(r.value, cmax, 1e-6 * cmax);
    EXPECT_LE(r.sampled, cmax * (1 + 1e-12));
  }
}

TEST(Bounds, PendulumTightBallMaximumMatchesADenseSearch) {
  const double m = 1, l = 1, P = 1, g = 9.81, cmax = P / (m + P);
  const Spec spec = pendulum(m, l, P);
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  // n is linear in e' and s: the maximum has s = gamma and [e; e'] on the circle of radius R.
  const double R = L.epsilon_tight * 0.1;
  auto n_on_circle = [&](double th) {
    const double e = R * std::cos(th), ed = R * std::sin(th);
    return std::max(cmax * (20 * ed + 100 * e + 100 * 0.1) - g / l * std::sin(e), g / l * std::sin(std::fabs(e)));
  };
  double best = 0, tb = 0;
  for (int k = 0; k < 200000; ++k) {
    const double th = 2 * kPi * k / 200000;
    if (n_on_circle(th) > best) best = n_on_circle(th), tb = th;
  }
  double lo = tb - 1e-4, hi = tb + 1e-4;
  for (int k = 0; k < 100; ++k) {
    const double x1 = hi - 0.618 * (hi - lo), x2 = lo + 0.618 * (hi - lo);
    if (n_on_circle(x1) > n_on_circle(x2)) hi = x2; else lo = x1;
  }
  const double N_exact = std::max(best, n_on_circle(0.5 * (lo + hi)));
  const BoundResult r = compute_bound(task(pr, L, LemmaVariant::Tight, BoundKind::N, 4000));
  EXPECT_NEAR(r.value, N_exact, 1e-6 * N_exact);
  EXPECT_LE(r.value, N_exact * (1 + 1e-12));
  EXPECT_LE(std::hypot(r.argmax.e[0], r.argmax.edot[0]), R * (1 + 1e-12));
}

TEST(Bounds, PerturbedPlantMatchesPerturbedDescription) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  DisturbanceEvaluator ev(pr);
  const PlantPoint point = corner(spec.uncertainty, std::string("+-+-+").substr(0, spec.uncertainty.size()), 0.37);
  ev.set_plant(point.relative.data(), point.payload);
  const Model reference = build_model(perturbed(spec.robot, spec.uncertainty, point));
  Data d1(3), d2(3);
  VecN q(3), v(3);
  q << 0.3, -0.7, 1.1;
  v << 0.5, -0.2, 0.9;
  const MatN D1 = mass_matrix(ev.plant(), d1, q), D2 = mass_matrix(reference, d2, q);
  EXPECT_LT((D1 - D2).norm(), 1e-13);
  const VecN h1 = bias_torque(ev.plant(), d1, q, v), h2 = bias_torque(reference, d2, q, v);
  EXPECT_LT((h1 - h2).norm(), 1e-12);
}

TEST(Bounds, DisturbanceMatchesDirectFormula34Corrected) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  const double tbeta = 0.05;
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, tbeta);
  DisturbanceEvaluator ev(pr);
  const int n = 3, p = spec.uncertainty.size();
  const SearchLayout at = pr.layout();
  std::vector<double> x(at.size(), 0.0);
  x[SearchLayout::time()] = 0.737;
  const double e[3] = {0.01, -0.02, 0.005}, ed[3] = {0.1, 0.05, -0.07}, s[3] = {0.03, -0.01, 0.02};
  for (int i = 0; i < n; ++i) x[at.e() + i] = e[i], x[at.edot() + i] = ed[i], x[at.s() + i] = s[i];
  PlantPoint point;
  point.payload = 0.4;
  for (int k = 0; k < p; ++k) point.relative.push_back((k % 2 ? -0.6 : 0.8) * spec.uncertainty.parameters[k].bound);
  for (int k = 0; k < p; ++k) x[at.relative() + k] = point.relative[k];
  x[at.payload()] = point.payload;
  const DisturbanceValue& val = ev.evaluate(x.data());
  // Direct: true plant at (q, q'), model at the held sample 14 (0.737 s / 50 ms).
  const auto traj = make_trajectory(spec.trajectory, n);
  const TrajectoryPoint d = traj->at(0.737), held = traj->at(14 * tbeta);
  const Model truth = build_model(perturbed(spec.robot, spec.uncertainty, point)), model = build_model(spec.robot);
  Data data(n);
  VecN E(n), Ed(n), S(n);
  for (int i = 0; i < n; ++i) E[i] = e[i], Ed[i] = ed[i], S[i] = s[i];
  const VecN q = d.q + E, qd = d.qd + Ed;
  const MatN D = mass_matrix(truth, data, q);
  const VecN h = bias_torque(truth, data, q, qd);
  const MatN Dh = mass_matrix(model, data, held.q);
  const VecN hh = bias_torque(model, data, held.q, held.qd);
  const MatN Dinv = D.inverse();
  const MatN dD = Dinv * Dh - MatN::Identity(n, n);
  const VecN nn = dD * (held.qdd - 20 * Ed - 100 * E - 100 * S) + (held.qdd - d.qdd) + Dinv * (hh - h);
  EXPECT_LT((val.n - nn).norm(), 1e-10 * nn.norm());
  EXPECT_LT((val.dD - dD).norm(), 1e-12);
  EXPECT_NEAR(val.sum_n, nn.cwiseAbs().sum(), 1e-10 * nn.norm());
}

TEST(Bounds, SameSeedSameNumbersWhateverTheThreads) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  std::vector<BoundTask> tasks;
  for (BoundKind k : {BoundKind::N, BoundKind::M_inf}) tasks.push_back(task(pr, L, LemmaVariant::Split, k, 1500));
  const std::vector<BoundResult> one = compute_bounds(tasks, 1), two = compute_bounds(tasks, 2);
  for (size_t i = 0; i < tasks.size(); ++i) {
    EXPECT_EQ(one[i].value, two[i].value);
    EXPECT_EQ(one[i].evaluations, two[i].evaluations);
    EXPECT_EQ(one[i].argmax.t, two[i].argmax.t);
  }
  tasks[0].seed = 2;
  EXPECT_NE(compute_bound(tasks[0]).sampled, one[0].sampled);
}

// Every index of the full layout belongs to exactly one named slot, in the documented order.
TEST(Bounds, SearchLayoutNamesEveryIndexOnce) {
  const SearchLayout at{3, 5};
  ASSERT_EQ(at.size(), 1 + 3 * 3 + 5 + 1);
  std::vector<int> seen(at.size(), 0);
  auto group = [&](int first, int count, SearchLayout::Group g) {
    for (int k = 0; k < count; ++k) {
      const SearchLayout::Slot slot = at.at(first + k);
      EXPECT_EQ(slot.group, g) << first + k;
      EXPECT_EQ(slot.k, k) << first + k;
      ++seen[first + k];
    }
  };
  group(SearchLayout::time(), 1, SearchLayout::Group::Time);
  group(at.e(), 3, SearchLayout::Group::E);
  group(at.edot(), 3, SearchLayout::Group::Edot);
  group(at.s(), 3, SearchLayout::Group::S);
  group(at.relative(), 5, SearchLayout::Group::Relative);
  group(at.payload(), 1, SearchLayout::Group::Payload);
  for (int c : seen) EXPECT_EQ(c, 1);
}

// The local search sees only an Objective. A linear function a.z over the unit ball has the
// closed-form maximum |a| at a / |a|; both methods reach it from inside the ball.
TEST(Bounds, LocalSearchReachesTheClosedFormMaximumOfALinearObjective) {
  struct Linear final : Objective {
    NormalisedSet ball{{-1.0, -1.0, -1.0}, {{0, 1, 2}}};
    double a[3] = {0.3, -0.4, 1.2};  // |a| = 1.3
    const NormalisedSet& set() const override { return ball; }
    double value(const double* z) override { return a[0] * z[0] + a[1] * z[1] + a[2] * z[2]; }
  } f;
  for (LocalMethod method : {LocalMethod::Bobyqa, LocalMethod::Ipopt}) {
    const LocalSearchResult r = refine_locally(f, {0.1, 0.1, 0.1}, 3000, method);
    ASSERT_EQ(r.z.size(), 3u);
    EXPECT_TRUE(f.ball.feasible(r.z.data()));
    EXPECT_NEAR(r.value, 1.3, 1e-6) << static_cast<int>(method);
    EXPECT_NEAR(r.z[2], 1.2 / 1.3, 1e-3) << static_cast<int>(method);
    EXPECT_LE(r.evaluations, 3000);
  }
}

// The quasi-random stage sees only a CubeObjective: it keeps every value in order, the first
// largest, skips NaN (no number) and records the best at 100, 200, 400, ... points and the end.
TEST(Bounds, SampledMaximumKeepsTheFirstLargestAndSkipsNaN) {
  struct Steps final : CubeObjective {
    int cube_dimension() const override { return 2; }
    double value_at(const double* u) override { return u[0] < 0.5 ? NAN : std::floor(4 * u[1]); }  // 0..3
  } f;
  const ScrambledHalton sequence(2, 7);
  const SampledMaximum s = sample_maximum(f, sequence, 1000);
  ASSERT_EQ(s.values.size(), 1000u);
  EXPECT_EQ(s.best, 3.0);
  EXPECT_EQ(s.values[s.best_index], 3.0);
  for (long j = 0; j < s.best_index; ++j) EXPECT_FALSE(s.values[j] >= 3.0) << j;
  long nan = 0;
  for (double v : s.values) nan += std::isnan(v);
  EXPECT_GT(nan, 400);  // about half the points
  const std::vector<long> at = {100, 200, 400, 800, 1000};
  ASSERT_EQ(s.checkpoints.size(), at.size());
  for (size_t i = 0; i < at.size(); ++i) EXPECT_EQ(s.checkpoints[i].first, at[i]);
  EXPECT_EQ(s.checkpoints.back().second, 3.0);
}

// The held sample follows the controllers' integer schedule (the T_beta event j at tick
// j * T_beta / T_alpha, run_tick), not a floating-point floor: at t = k T_beta computed in
// seconds it is sample k, although t / T_beta rounds just below k for some k (there a plain
// floor would hold sample k - 1).
TEST(Bounds, HeldSampleFollowsTheTickScheduleNotAFloatingFloor) {
  Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  ASSERT_EQ(spec.sampling.talpha, 0.001);
  const double tbeta = 0.03;
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, tbeta);
  ASSERT_EQ(pr.period.ticks, 30);
  ASSERT_GT(pr.samples(), 60);
  int floor_misses = 0;
  for (int k = 0; k < pr.samples(); ++k) {
    const double t = k * tbeta;
    EXPECT_EQ(pr.sample_index(t), k) << "t = " << t;
    if (static_cast<int>(std::floor(t / tbeta)) != k) ++floor_misses;  // e.g. k = 11, 15, 22
    if (k > 0) {
      EXPECT_EQ(pr.sample_index(t - 0.5 * spec.sampling.talpha), k - 1) << "t = " << t;
    }
    if (k + 1 < pr.samples()) {
      EXPECT_EQ(pr.sample_index(t + tbeta - 0.5 * spec.sampling.talpha), k) << "t = " << t;
    }
  }
  EXPECT_GT(floor_misses, 0);  // the case this rule is for occurs on this grid
  EXPECT_EQ(pr.sample_index(-1.0), 0);
  EXPECT_EQ(pr.sample_index(1e300), pr.samples() - 1);
  EXPECT_THROW(make_disturbance_problem(run_inputs(spec), spec.gains, 0.0305), InputError);  // no whole tick count
}

// The problem is built from what it uses (robot, uncertainty set, trajectory, the run's gains,
// sampling): other gains need no copied Spec, and give the problem a RunInputs carrying them gives.
TEST(Bounds, ProblemFromItsPartsEqualsTheProblemOfARunWithThoseGains) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  ProposedGains other = spec.gains;
  other.kv *= 2.0, other.ks = 37.0;
  const DisturbanceProblem a = make_disturbance_problem(spec.robot, spec.uncertainty, spec.trajectory, other, 0.05,
                                                        spec.sampling.talpha);
  RunInputs run = run_inputs(spec);
  run.gains = other;
  const DisturbanceProblem b = make_disturbance_problem(run, run.gains, 0.05);
  EXPECT_EQ(a.kv, other.kv);
  EXPECT_EQ(a.ks, 37.0);
  EXPECT_EQ(a.period.ticks, 50);
  ASSERT_EQ(a.samples(), b.samples());
  for (int k = 0; k < a.samples(); ++k) {
    EXPECT_EQ(a.qbar[k], b.qbar[k]);
    EXPECT_EQ(a.Dhat[k], b.Dhat[k]);
    EXPECT_EQ(a.hhat[k], b.hhat[k]);
  }
}

// The sampling's points are the digit-by-digit definition of quasi_random.hpp (radical
// inverse in the j-th prime base, digit position pos permuted by its own seeded shuffle),
// written out here independently of the class's flat tables and 32-bit division.
TEST(Bounds, HaltonPointsAreTheDigitByDigitDefinition) {
  const int dim = 12;
  const std::uint64_t seed = 1 * 1000003ull + 2;
  const ScrambledHalton sequence(dim, seed);
  const int primes[dim] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37};
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 12345);
  std::vector<std::vector<int>> perm(dim * 24);
  for (int j = 0; j < dim; ++j)
    for (int pos = 0; pos < 24; ++pos) {
      std::vector<int>& p = perm[j * 24 + pos];
      for (int i = 0; i < primes[j]; ++i) p.push_back(i);
      for (int i = primes[j] - 1; i > 0; --i) std::swap(p[i], p[rng() % static_cast<std::uint64_t>(i + 1)]);
    }
  std::vector<double> u(dim);
  for (std::uint64_t index : {1ull, 2ull, 17ull, 15000ull, 4294967295ull, 4294967296ull, 123456789012ull}) {
    sequence.point(index, u.data());
    for (int j = 0; j < dim; ++j) {
      std::uint64_t k = index;
      double scale = 1.0 / primes[j], value = 0.0;
      for (int pos = 0; pos < 24 && scale > 1e-17; ++pos) {
        value += perm[j * 24 + pos][k % primes[j]] * scale;
        k /= primes[j];
        scale /= primes[j];
      }
      EXPECT_EQ(u[j], value < 1.0 ? value : 0.9999999999999999) << "index " << index << ", coordinate " << j;
    }
  }
}

// Skipping the spectral norm (need_norm_dD = false, what every bound but M asks) changes no
// other output; the norm is then NaN, never a stale value.
TEST(Bounds, SpectralNormIsSkippedOnlyWhereNotAskedFor) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.05);
  DisturbanceEvaluator full(pr), lean(pr);
  const SearchLayout at = pr.layout();
  std::vector<double> x(at.size(), 0.0);
  x[SearchLayout::time()] = 0.737;
  for (int i = at.e(); i < at.relative(); ++i) x[i] = 0.003 * (i % 5) - 0.005;
  for (int k = 0; k < pr.p; ++k) x[at.relative() + k] = (k % 2 ? -0.5 : 0.7) * spec.uncertainty.parameters[k].bound;
  x[at.payload()] = 0.3;
  const DisturbanceValue a = full.evaluate(x.data(), -1, true, true);
  const DisturbanceValue& b = lean.evaluate(x.data(), -1, true, false);
  EXPECT_TRUE(std::isnan(b.norm_dD));
  EXPECT_GT(a.norm_dD, 0.0);
  EXPECT_EQ(a.norm_n, b.norm_n);
  EXPECT_EQ(a.sum_n, b.sum_n);
  EXPECT_EQ(a.sum_dD, b.sum_dD);
  EXPECT_EQ(a.n, b.n);
  EXPECT_EQ(a.dD, b.dD);
}

// compute_bounds runs the largest budgets first; every result is still the one of its own
// task, in task order, whatever the threads.
TEST(Bounds, MixedBudgetsKeepEachResultWithItsTask) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  std::vector<BoundTask> tasks;
  tasks.push_back(task(pr, L, LemmaVariant::Split, BoundKind::M, 200));
  tasks.push_back(task(pr, L, LemmaVariant::Split, BoundKind::N_inf, 900));
  tasks.push_back(task(pr, L, LemmaVariant::Tight, BoundKind::M_inf, 300));
  const std::vector<BoundResult> two = compute_bounds(tasks, 2);
  ASSERT_EQ(two.size(), tasks.size());
  for (size_t i = 0; i < tasks.size(); ++i) {
    const BoundResult alone = compute_bound(tasks[i]);
    EXPECT_EQ(two[i].kind, tasks[i].kind) << i;
    EXPECT_EQ(two[i].value, alone.value) << i;
    EXPECT_EQ(two[i].evaluations, alone.evaluations) << i;
  }
}

}  // namespace
}  // namespace cdcsynth
