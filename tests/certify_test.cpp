// Certified bounds M, M_inf: the upper bound is >= every value the sampled search or a
// dense random scan finds, and on the 1-DOF pendulum with an unknown payload, where
// M = M_inf = P / (m + P) exactly, it is >= that value and within the tolerance.
#include "cdcsynth/analysis/certify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <random>

#include <Eigen/LU>

#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/control/trajectory.hpp"
#include "../src/analysis/disturbance_evaluator.hpp"
#include "../src/analysis/search_space.hpp"
#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

using test::kPi;

std::mt19937& rng_mt(int seed) {
  static std::mt19937 r;
  r.seed(seed);
  return r;
}

// A point mass m at distance l; no parameter error, payload p in [0, P] at the tip:
// D = (m + p) l^2 in every configuration, D^ = m l^2, so dD = -p / (m + p).
Spec moving_pendulum(double m, double l, double P) {
  Spec s = test::point_mass_pendulum(m, l, P);
  s.trajectory.q_final = VecN::Constant(1, -kPi / 4);  // moving: t matters
  s.trajectory.duration = 0.5;
  return s;
}

BoundTask make_task(const DisturbanceProblem& pr, const LemmaConstants& L, LemmaVariant v,
                    BoundKind k, double gamma) {
  BoundTask t;
  t.problem = &pr;
  t.kind = k;
  t.gamma = gamma;
  t.neighbourhood = neighbourhood(L, v, k == BoundKind::N_inf || k == BoundKind::M_inf, gamma);
  t.budget = 4000;
  return t;
}

TEST(Certify, PendulumPayloadMaximumIsEnclosedWithinTolerance) {
  const double m = 1, l = 1, P = 1, exact = P / (m + P);
  const Spec spec = moving_pendulum(m, l, P);
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.05);
  CertifyOptions opt;
  opt.tol = 1e-3;
  for (BoundKind k : {BoundKind::M, BoundKind::M_inf}) {
    const CertifiedBound c = certify_bound(make_task(pr, L, LemmaVariant::Split, k, 0.1), 0.0, opt);
    EXPECT_EQ(c.status, "converged") << to_string(k);
    EXPECT_GE(c.upper, exact) << to_string(k);
    EXPECT_LE(c.upper, exact * (1 + opt.tol)) << to_string(k);
    EXPECT_LE(c.lower, exact * (1 + 1e-12));
    EXPECT_GE(c.lower, exact * (1 - opt.tol));
  }
}

// Every value of the bound at random points of the set (and the sampled maximum) is below
// the certified upper bound; where `converges`, the gap closes to the tolerance.
// `sampling`: the sampled search's evaluations (the lower bound the branch and bound starts from;
// analyze's default is 20 000).
void check_against_scan(Spec spec, LemmaVariant variant, BoundKind kind, double tbeta, double payload_max,
                        double seconds, bool converges, long boxes = 400000, long sampling = 4000,
                        CertifiedBound* out = nullptr) {
  spec.uncertainty.payload_max = payload_max;
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, tbeta);
  BoundTask task = make_task(pr, L, variant, kind, spec.gains.gamma);
  task.budget = sampling;
  const BoundResult sampled = compute_bound(task);
  CertifyOptions opt;
  opt.max_seconds = seconds;
  opt.max_boxes = boxes;
  const CertifiedBound c = certify_bound(task, sampled.value, opt);
  if (out) *out = c;
  EXPECT_GE(c.upper, sampled.value);
  EXPECT_TRUE(std::isfinite(c.upper));
  if (converges) {
    EXPECT_EQ(c.status, "converged");
    EXPECT_LE(c.upper, (1 + opt.tol) * c.lower);
    // M and M_inf below 1 converge on their margin 1 - M as well (what Corollaries 1-2 divide by)
    if ((kind == BoundKind::M || kind == BoundKind::M_inf) && c.lower < 1) {
      EXPECT_GE(1 - c.upper, (1 - c.lower) / (1 + opt.tol) - 1e-12) << c.lower << " " << c.upper;
    }
  }
  // A dense random scan: t anywhere, (e, e', s) on and inside the sets, parameters at
  // corners and inside, every payload.
  DisturbanceEvaluator ev(pr);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1), sym(-1, 1);
  const Neighbourhood& nb = task.neighbourhood;
  const int n = pr.n;
  const bool inf = kind == BoundKind::M_inf || kind == BoundKind::N_inf;
  const bool need_n = kind == BoundKind::N || kind == BoundKind::N_inf;
  std::vector<double> x(pr.dimension(), 0.0);
  double scan = 0;
  std::vector<double> cell_scan(pr.samples(), 0.0);  // per held-sample cell
  auto ball = [&](VecN& v, double radius, bool surface) {
    v *= (surface ? 1.0 : u(rng)) * radius / v.norm();
  };
  for (int j = 0; j < 20000; ++j) {
    x[0] = u(rng) * pr.duration;
    const bool surface = j % 2;
    VecN e = test::random_vec(rng_mt(j), n, 1.0), ed = test::random_vec(rng_mt(j + 7), n, 1.0),
         sv = test::random_vec(rng_mt(j + 13), n, 1.0);
    if (inf) {
      for (int i = 0; i < n; ++i) {
        if (surface) e[i] = e[i] > 0 ? 1 : -1, ed[i] = ed[i] > 0 ? 1 : -1, sv[i] = sv[i] > 0 ? 1 : -1;
        e[i] *= nb.box_e[i], ed[i] *= nb.box_edot[i], sv[i] *= spec.gains.gamma;
      }
    } else if (nb.joint_ball) {
      VecN z(2 * n);
      z << e, ed;
      ball(z, nb.radius_state, surface);
      e = z.head(n), ed = z.tail(n);
      ball(sv, spec.gains.gamma, surface);
    } else {
      ball(e, nb.radius_e, surface), ball(ed, nb.radius_edot, surface), ball(sv, spec.gains.gamma, surface);
    }
    for (int i = 0; i < n; ++i) x[1 + i] = e[i], x[1 + n + i] = ed[i], x[1 + 2 * n + i] = sv[i];
    for (int k = 0; k < pr.p; ++k) {
      const double b = pr.uncertainty.parameters[k].bound;
      x[1 + 3 * n + k] = j % 3 ? (sym(rng) > 0 ? b : -b) : sym(rng) * b;
    }
    x[1 + 3 * n + pr.p] = pr.uncertainty.payload_min +
                          (j % 2 ? 1.0 : u(rng)) * (pr.uncertainty.payload_max - pr.uncertainty.payload_min);
    const DisturbanceValue& v = ev.evaluate(x.data(), -1, need_n);
    const double f = kind == BoundKind::M ? v.norm_dD : kind == BoundKind::M_inf ? v.sum_dD
                   : kind == BoundKind::N ? v.norm_n : v.sum_n;
    scan = std::max(scan, f);
    const int k = pr.sample_index(x[0]);
    cell_scan[k] = std::max(cell_scan[k], f);
  }
  EXPECT_GE(c.upper, scan);
  EXPECT_GT(scan, 0.5 * c.lower);  // the scan saw the same magnitude (the test is not vacuous)
  // each cell's proven bound (boxes over several cells count for each of them) above its values
  ASSERT_EQ(c.cells.size(), static_cast<size_t>(pr.samples()));
  for (int k = 0; k < pr.samples(); ++k) EXPECT_GE(c.cells[k].upper, cell_scan[k]) << "cell " << k;
  // the attained lower bound, where a box centre gave it: its t in its cell, its value again
  if (!c.lower_x.empty()) {
    EXPECT_GE(c.lower_x[0], c.cells[c.lower_sample].t_lo);
    EXPECT_LE(c.lower_x[0], c.cells[c.lower_sample].t_hi);
    const DisturbanceValue& v = ev.evaluate(c.lower_x.data(), c.lower_sample, need_n);
    const double f = kind == BoundKind::M ? v.norm_dD : kind == BoundKind::M_inf ? v.sum_dD
                   : kind == BoundKind::N ? v.norm_n : v.sum_n;
    EXPECT_NEAR(f, c.lower, 1e-12 * c.lower);
  }
}

void check_against_scan(const std::string& spec_file, LemmaVariant variant, BoundKind kind, double tbeta,
                        double payload_max, double seconds, bool converges, long boxes = 400000,
                        long sampling = 4000) {
  check_against_scan(load_spec(test::source_path(spec_file)), variant, kind, tbeta, payload_max, seconds, converges,
                     boxes, sampling);
}

TEST(Certify, Paper3dofSplitMConvergesWithoutPayload) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Split, BoundKind::M, 0.01, 0.0, 1e9, true);
}
TEST(Certify, Paper3dofSplitMinfConvergesWithoutPayload) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Split, BoundKind::M_inf, 0.05, 0.0, 1e9, true);
}
// The tight variant's M has its maximum on the sphere of the e-ball (radius 0.23 rad), where a
// box's corner lies outside the ball: with the dilation bound's first term over the ball as well
// it converges, on its margin 1 - M, in 17 182 boxes at 50 ms (0.92 % after 40 000 without it,
// 21 December 2026).
TEST(Certify, Paper3dofTightMConvergesWithoutPayload) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Tight, BoundKind::M, 0.05, 0.0, 1e9, true, 40000);
}
// With the payload range 0-0.5 kg M is 0.978, near 1: it converges on its margin 1 - M
// (0.022 % on M itself, 7593 boxes at 10 ms, 21 December 2026), and must be above everything
// sampled. Every budget here is a box count, never a time (a 3-s limit left no upper bound
// under ASan, where each box costs several times more): the result must not depend on the
// machine or its load.
TEST(Certify, Paper3dofSplitMWithPayloadIsAboveEverySampledValue) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Split, BoundKind::M, 0.01, 0.5, 1e9, true, 60000);
}
// N converges since its remainder near the lower bound enters the dual form as the box it is
// (7563 boxes at 21 December 2026; 11 559 before).
TEST(Certify, Paper3dofSplitNConvergesAboveEverySampledValue) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Split, BoundKind::N, 0.05, 0.0, 1e9, true, 10000);
}
// A CSV trajectory (certify_eval.cpp's spline enclosure): paper3dof's cycloid written as rows
// every 10 ms, so that each 50 ms cell holds four knots. Its split N with payload converges above
// every value a scan of the set finds, and within 1.5 % of the closed form's certified bound
// (the spline is within about 1e-7 rad/s^2 of the cycloid's q''_d).
TEST(Certify, CsvTrajectorySplitNConvergesLikeItsClosedFormAboveEverySampledValue) {
  const Spec closed = load_spec(test::source_path("specs/paper3dof.yaml"));
  const std::unique_ptr<Trajectory> cyc = make_trajectory(closed.trajectory, 3);
  Spec csv = closed;
  csv.trajectory.type = "csv";
  csv.trajectory.file = test::temp_dir("certify_csv") + "/cycloid.csv";
  {
    std::ofstream out(csv.trajectory.file);
    out << std::setprecision(17) << "t,q1,q2,q3\n";
    for (int r = 0; r <= 200; ++r) {
      const double t = 0.01 * r;
      const VecN q = cyc->at(t).q;
      out << t << "," << q[0] << "," << q[1] << "," << q[2] << "\n";
    }
  }
  CertifiedBound from_csv;
  check_against_scan(csv, LemmaVariant::Split, BoundKind::N, 0.05, 0.5, 1e9, true, 20000, 4000, &from_csv);
  const LemmaConstants L = compute_lemma(closed.gains.kv, closed.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(closed), closed.gains, 0.05);
  const BoundTask task = make_task(pr, L, LemmaVariant::Split, BoundKind::N, closed.gains.gamma);
  const CertifiedBound c = certify_bound(task, compute_bound(task).value, CertifyOptions{});
  EXPECT_EQ(c.status, "converged");
  EXPECT_NEAR(from_csv.upper, c.upper, 0.015 * c.upper);
}
// The tight variant's joint ball [e; e'] (e' handled exactly inside it) and N_inf's boxes.
TEST(Certify, Paper3dofTightNIsAboveEverySampledValue) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Tight, BoundKind::N, 0.05, 0.0, 1e9, false, 15000);
}
// At 10 ms the root boxes cover five cells each (CertifyOptions::root_span) and split their cells
// in two when t is chosen: every cell's bound and the whole above what a scan finds.
TEST(Certify, Paper3dofBoxesOverSeveralCellsAt10msAreAboveEverySampledValue) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Tight, BoundKind::N, 0.01, 0.0, 1e9, false, 6000);
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Split, BoundKind::N_inf, 0.01, 0.5, 1e9, false, 3000);
  // and they are in effect: the tight variant's N at 10 ms, where every cell's tree grew to about
  // the same bound, gets a lower one from the same boxes (4.33 against 11.3 % at 40 000 boxes)
  Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  spec.uncertainty.payload_max = 0;
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  const BoundTask task = make_task(pr, L, LemmaVariant::Tight, BoundKind::N, spec.gains.gamma);
  const double lower = compute_bound(task).value;
  CertifyOptions roots, cells;
  roots.max_boxes = cells.max_boxes = 6000;
  cells.root_span = 0;
  EXPECT_LT(certify_bound(task, lower, roots).upper, certify_bound(task, lower, cells).upper);
  // Not on a long chain (puma560: more box coordinates than one second-order form takes), where
  // they lost: there every root is one cell, whatever root_span says.
  const Spec puma = load_spec(test::source_path("specs/puma560.yaml"));
  const LemmaConstants Lp = compute_lemma(puma.gains.kv, puma.gains.kp);
  const DisturbanceProblem pp = make_disturbance_problem(run_inputs(puma), puma.gains, 0.01);
  const BoundTask tp = make_task(pp, Lp, LemmaVariant::Split, BoundKind::N, puma.gains.gamma);
  roots.max_boxes = cells.max_boxes = 400;
  const CertifiedBound a = certify_bound(tp, 0.0, roots), b = certify_bound(tp, 0.0, cells);
  EXPECT_EQ(a.upper, b.upper);
  EXPECT_EQ(a.boxes, b.boxes);
}
// N_inf with the payload converges since its e' part is bounded over cells of the e' box
// together with the quadratic part (bound(); 7657 boxes at 21 December 2026, 1.98 % after 40 000
// without): above every sampled value and within the tolerance.
TEST(Certify, Paper3dofSplitNinfWithPayloadConvergesAboveEverySampledValue) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Split, BoundKind::N_inf, 0.05, 0.5, 1e9, true, 15000);
}
TEST(Certify, Planar2TightNinfIsAboveEverySampledValue) {
  check_against_scan("specs/planar2.yaml", LemmaVariant::Tight, BoundKind::N_inf, 0.05, 0.0, 1e9, false, 15000);
}

// The drive train in the interval plant (docs/analysis.md §4a): the Panda's armature with its
// 10 % uncertainty (M over 37 free coordinates), viscous friction in N (linear in e', in the
// A(y) e' term), and Coulomb friction (its velocity held at q'_d in N's structure, plus a remainder).
TEST(Certify, PandasMWithItsArmatureIsAboveEverySampledValue) {
  const Spec spec = load_spec(test::source_path("specs/panda.yaml"));
  ASSERT_TRUE(spec.robot.has_drive_train());
  check_against_scan(spec, LemmaVariant::Split, BoundKind::M, 0.05, spec.uncertainty.payload_max, 1e9, false, 1500);
}
TEST(Certify, ViscousFrictionSplitNIsAboveEverySampledValue) {
  const Spec spec = load_spec(test::paper3dof_with_drive_train(
      "certify_viscous", "armature: [0.02, 0.01, 0.005], viscous: [0.8, 0.5, 0.3]", "armature: 0.1\n  viscous: 0.2"));
  check_against_scan(spec, LemmaVariant::Split, BoundKind::N, 0.05, 0.0, 1e9, false, 15000);
}
// Coulomb friction (0.2 N m, +-10 %): N and N_inf hold its velocity at q'_d in the structured
// part and bound the rest as a remainder (docs/analysis.md §4a); above every sampled value.
TEST(Certify, CoulombFrictionSplitNAndNinfAreAboveEverySampledValue) {
  const Spec spec = load_spec(test::paper3dof_with_drive_train("certify_coulomb", "coulomb: 0.2", "coulomb: 0.1"));
  ASSERT_TRUE(spec.robot.has_drive_train());
  check_against_scan(spec, LemmaVariant::Split, BoundKind::N, 0.05, 0.0, 1e9, false, 2000);
  check_against_scan(spec, LemmaVariant::Split, BoundKind::N_inf, 0.05, 0.0, 1e9, false, 2000);
  check_against_scan(spec, LemmaVariant::Split, BoundKind::M, 0.05, 0.0, 1e9, true);
}
// One N box around the sampled maximum, bounded as the branch and bound would bound it near the
// lower bound (its parent within the second-order gate, so the refined form with its vertex form
// runs): the bound is above every value of n inside the box (its box coordinates uniform, e'
// and s anywhere in their balls). Boxes of a few half-widths, split and tight.
namespace {
// Returns the number of boxes bounded (finite).
// The sampled argmax in z (its cell's t span), and boxes about it: e' and s are held at 0 in a
// box (their balls or boxes are bounded exactly, never split), the rest within `half` of it.
struct ArgmaxBoxes {
  int cell;
  double t_lo, t_hi;
  std::vector<double> zs;
  std::vector<char> held;
  ArgmaxBoxes(const DisturbanceProblem& pr, const SearchSpace& space, const BoundArgmax& a)
      : cell(a.sample), t_lo(pr.sample_time(cell)), t_hi(std::min(pr.sample_time(cell + 1), pr.duration)),
        zs(space.free()), held(space.free(), 0) {
    const int n = pr.n;
    std::vector<double> x(pr.dimension(), 0.0);
    x[0] = a.t;
    for (int i = 0; i < n; ++i) x[1 + i] = a.e[i], x[1 + n + i] = a.edot[i], x[1 + 2 * n + i] = a.s[i];
    for (int k = 0; k < pr.p; ++k) x[1 + 3 * n + k] = a.relative[k];
    x[pr.layout().payload()] = a.payload;
    space.to_z(x.data(), t_lo, t_hi, zs.data());
    const SearchLayout layout = pr.layout();
    for (int j = 0; j < space.free(); ++j) {
      const SearchLayout::Group g = layout.at(space.full_index[j]).group;
      held[j] = g == SearchLayout::Group::Edot || g == SearchLayout::Group::S;
    }
  }
  void box(const SearchSpace& space, double half, std::vector<double>& lo, std::vector<double>& hi) const {
    const int m = space.free();
    lo.resize(m), hi.resize(m);
    for (int j = 0; j < m; ++j) {
      lo[j] = held[j] ? 0.0 : std::max(space.z_lower[j], zs[j] - half);
      hi[j] = held[j] ? 0.0 : std::min(1.0, zs[j] + half);
    }
  }
};

// One bound's problem, its sampled maximum and the boxes about it (ArgmaxBoxes), built in place
// (task, space and at point into the members before them: not copied or moved).
struct NearMaximum {
  LemmaConstants L;
  DisturbanceProblem pr;
  BoundTask task;
  BoundResult sampled;
  SearchSpace space;
  ArgmaxBoxes at;
  NearMaximum(const Spec& spec, double t_beta, LemmaVariant variant, BoundKind kind)
      : L(compute_lemma(spec.gains.kv, spec.gains.kp)),
        pr(make_disturbance_problem(run_inputs(spec), spec.gains, t_beta)),
        task(make_task(pr, L, variant, kind, spec.gains.gamma)),
        sampled(compute_bound(task)),
        space(pr, task.neighbourhood, task.gamma, kind),
        at(pr, space, sampled.argmax) {}
  NearMaximum(const NearMaximum&) = delete;
  NearMaximum& operator=(const NearMaximum&) = delete;
};

// The largest value of the bound found inside the box [lo, hi] of at.cell (e' and s over what
// their balls or boxes leave): up to 4000 points of the set (`inside` counts them), half of
// them with e' and s on their spheres or vertices, where maxima are, from `start` if given
// (a point of the box), then a random ascent from the best one, inside the box and the balls.
// With `last` > at.cell, t's z spans cells at.cell..last (at.t_lo to the end of cell last) and
// each point is evaluated with the sample of its own cell, or with `any_sample` with any of
// them (the pairs a box over those cells encloses too).
double sampled_box_max(const SearchSpace& space, DisturbanceEvaluator& ev, const ArgmaxBoxes& at, BoundKind kind,
                       const std::vector<double>& lo, const std::vector<double>& hi,
                       const std::vector<double>* start, std::mt19937& rng, int& inside, int last = -1,
                       bool any_sample = false) {
  const int m = space.free();
  const DisturbanceProblem& pr = *space.pr;
  const double t_hi = last > at.cell ? std::min(pr.sample_time(last + 1), pr.duration) : at.t_hi;
  auto value = [&](const double* z, std::vector<double>& x) {
    space.to_full(z, at.t_lo, t_hi, x.data());
    int cell = at.cell;
    if (any_sample && last > at.cell)
      cell = std::uniform_int_distribution<int>(at.cell, last)(rng);
    else
      while (cell < last && !(x[0] <= std::min(pr.sample_time(cell + 1), pr.duration))) ++cell;
    return space.value(ev.evaluate(x.data(), cell, true));
  };
  const std::vector<char>& held = at.held;
  std::vector<double> x(space.pr->dimension(), 0.0), z(m), zbest;
  double most = -std::numeric_limits<double>::infinity();
  if (start) {
    zbest = *start;
    most = value(start->data(), x);
  }
  inside = 0;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 40000 && inside < 4000; ++trial) {
    for (int j = 0; j < m; ++j) z[j] = held[j] ? 0.0 : lo[j] + unit(rng) * (hi[j] - lo[j]);
    if (kind == BoundKind::N_inf)
      for (int j = 0; j < m; ++j)
        if (held[j]) z[j] = trial % 2 ? (unit(rng) < 0.5 ? -1.0 : 1.0) : 2 * unit(rng) - 1;
    // e' and s in what their balls leave: on the sphere half of the time (where maxima are)
    for (const auto& ball : space.balls) {
      double used = 0;
      std::vector<int> free;
      for (int j : ball) {
        if (held[j]) free.push_back(j);
        else used += z[j] * z[j];
      }
      if (free.empty() || used >= 1) continue;
      double norm = 0;
      for (int j : free) z[j] = gauss(rng), norm += z[j] * z[j];
      const double radius = std::sqrt(1 - used) * (trial % 2 ? 1.0 : std::pow(unit(rng), 1.0 / free.size()));
      for (int j : free) z[j] *= radius / std::sqrt(norm) * (1 - 1e-12);
    }
    if (!space.feasible(z.data())) continue;
    ++inside;
    const double v = value(z.data(), x);
    if (v > most) most = v, zbest = z;
  }
  for (int step = 0; step < 6000 && !zbest.empty(); ++step) {
    z = zbest;
    const double scale = 0.1 * std::pow(0.999, step);
    for (int j = 0; j < m; ++j) {
      z[j] += scale * gauss(rng);
      if (!held[j]) z[j] = std::min(hi[j], std::max(lo[j], z[j]));
    }
    if (!space.feasible(z.data())) continue;
    const double v = value(z.data(), x);
    if (v > most) most = v, zbest = z;
  }
  return most;
}

// N or N_inf (e' and s then over their boxes: a vertex half of the time, where maxima are).
int check_n_boxes_near_the_maximum(const Spec& spec, double t_beta, const std::vector<LemmaVariant>& variants,
                                   const std::vector<double>& halves, BoundKind kind = BoundKind::N) {
  int bounded = 0;
  for (LemmaVariant variant : variants) {
    const NearMaximum nm(spec, t_beta, variant, kind);
    const DisturbanceProblem& pr = nm.pr;
    const BoundTask& task = nm.task;
    const BoundResult& sampled = nm.sampled;
    const SearchSpace& space = nm.space;
    const ArgmaxBoxes& at = nm.at;
    const int cell = at.cell;
    const std::vector<double>& zs = at.zs;
    DisturbanceEvaluator ev(pr);
    std::mt19937 rng(11);
    for (double half : halves) {
      std::vector<double> lo, hi;
      at.box(space, half, lo, hi);
      const double upper = certify_box_upper(task, cell, lo, hi, sampled.value, 1.2 * sampled.value);
      if (!std::isfinite(upper)) continue;
      ++bounded;
      int inside = 0;
      // the sampled maximum itself is in the box: its value is attained there
      const double most = sampled_box_max(space, ev, at, kind, lo, hi, &zs, rng, inside);
      EXPECT_GT(inside, 1000) << "half-width " << half;
      EXPECT_GE(upper, most) << (variant == LemmaVariant::Split ? "split" : "tight") << ", half-width " << half;
      EXPECT_GT(most, 0.5 * sampled.value);  // the box is where the maximum is (the test is not vacuous)
    }
  }
  return bounded;
}
}  // namespace

TEST(Certify, NBoxNearTheMaximumIsAboveEveryValueInsideIt) {
  Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  spec.uncertainty.payload_max = 0;
  EXPECT_GE(check_n_boxes_near_the_maximum(spec, 0.05, {LemmaVariant::Split, LemmaVariant::Tight}, {0.03, 0.1, 0.3}), 4);
}

// The branch and bound's root boxes cover the held-sample cells of 50 ms at once
// (CertifyOptions::root_span): t's z spans their union and q''bar_d, h^_d, D^_d enter as their hulls. Such a
// box, over five cells about the sampled maximum at 10 ms, bounds every value of each cell's own
// set inside it (t anywhere in the union, each point evaluated with its own cell's sample),
// for N and N_inf, tight and split, with the payload range.
TEST(Certify, BoxOverSeveralCellsIsAboveEveryValueOfEachOfThem) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  int bounded = 0;
  for (LemmaVariant variant : {LemmaVariant::Tight, LemmaVariant::Split})
    for (BoundKind kind : {BoundKind::N, BoundKind::N_inf}) {
      const NearMaximum nm(spec, 0.01, variant, kind);
      const SearchSpace& space = nm.space;
      const int samples = nm.pr.samples();
      const int first = std::max(0, std::min(samples - 5, nm.at.cell - 2)), last = first + 4;
      ArgmaxBoxes at = nm.at;
      at.cell = first, at.t_lo = nm.pr.sample_time(first);
      int tz = -1;
      for (int j = 0; j < space.free(); ++j)
        if (nm.pr.layout().at(space.full_index[j]).group == SearchLayout::Group::Time) tz = j;
      ASSERT_GE(tz, 0);
      DisturbanceEvaluator ev(nm.pr);
      std::mt19937 rng(17);
      for (double half : {0.01, 0.2}) {
        std::vector<double> lo, hi;
        at.box(space, half, lo, hi);
        lo[tz] = 0.0, hi[tz] = 1.0;
        const double upper = certify_box_upper(nm.task, first, lo, hi, nm.sampled.value, 1.2 * nm.sampled.value, {}, last);
        const std::string what = std::string(variant == LemmaVariant::Tight ? "tight " : "split ") + to_string(kind) +
                                 ", half-width " + std::to_string(half);
        if (!std::isfinite(upper)) continue;
        ++bounded;
        int inside = 0;
        const double most = sampled_box_max(space, ev, at, kind, lo, hi, nullptr, rng, inside, last);
        EXPECT_GT(inside, 1000) << what;
        EXPECT_GE(upper, most) << what;
        EXPECT_GT(most, 0.5 * nm.sampled.value) << what << ": the box is where the maximum is";
        // and every pair of a t and a sample of those cells (what the hulls enclose), which comes
        // close to the bound: t, or a sample, left out of the box's enclosure shows here
        const double relaxed = sampled_box_max(space, ev, at, kind, lo, hi, nullptr, rng, inside, last, true);
        EXPECT_GE(upper, relaxed) << what;
        printf("DBG %s upper %g most %g relaxed %g\n", what.c_str(), upper, most, relaxed);
      }
    }
  EXPECT_GE(bounded, 6);
}

// The tight variant's joint ball [e; e'] once e is split: the e columns and e' as one block of
// the unit ball, the centre moved to z_e = 0 (certify.cpp, plain_form's joint form). With a
// payload range, where that form wins on most boxes: boxes about random points of the e-ball
// (the rest of the box about the sampled maximum's point) bound every value found in them, with
// a lower bound low enough that the joint form runs; and on the box about the sampled maximum
// the bound is within 0.5 % of it at half-width 0.025 (1.55 % without the joint form, 0.21 %
// with it, 21 December 2026).
TEST(Certify, TightNJointBallFormOnSplitBoxesIsAboveEveryValueInsideThem) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  const NearMaximum nm(spec, 0.05, LemmaVariant::Tight, BoundKind::N);
  const DisturbanceProblem& pr = nm.pr;
  const BoundTask& task = nm.task;
  const BoundResult& sampled = nm.sampled;
  const SearchSpace& space = nm.space;
  const ArgmaxBoxes& at = nm.at;
  const SearchLayout layout = pr.layout();
  std::vector<int> e_index;
  for (int j = 0; j < space.free(); ++j)
    if (layout.at(space.full_index[j]).group == SearchLayout::Group::E) e_index.push_back(j);
  ASSERT_EQ(e_index.size(), 3u);
  DisturbanceEvaluator ev(pr);
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int bounded = 0;
  for (double half : {0.025, 0.05, 0.1}) {
    for (int trial = 0; trial < 8; ++trial) {
      std::vector<double> lo, hi;
      at.box(space, half, lo, hi);
      double norm = 0, dir[3];
      for (double& d : dir) d = gauss(rng), norm += d * d;
      const double radius = 0.85 + 0.14 * unit(rng);
      for (int a = 0; a < 3; ++a) {
        const int j = e_index[a];
        const double c = dir[a] / std::sqrt(norm) * radius;
        lo[j] = std::max(-1.0, c - half), hi[j] = std::min(1.0, c + half);
      }
      int inside = 0;
      const double most = sampled_box_max(space, ev, at, BoundKind::N, lo, hi, nullptr, rng, inside);
      if (inside < 1000) continue;
      const double lower = 0.5 * most;
      const double upper = certify_box_upper(task, at.cell, lo, hi, lower, 1.2 * lower);
      if (!std::isfinite(upper)) continue;
      ++bounded;
      EXPECT_GE(upper, most) << "half-width " << half << ", trial " << trial << ": " << upper << " " << most;
    }
  }
  EXPECT_GE(bounded, 16);
  std::vector<double> lo, hi;
  at.box(space, 0.025, lo, hi);
  int inside = 0;
  const double most = sampled_box_max(space, ev, at, BoundKind::N, lo, hi, &at.zs, rng, inside);
  const double upper = certify_box_upper(task, at.cell, lo, hi, sampled.value, 1.2 * sampled.value);
  EXPECT_GE(upper, most);
  EXPECT_LE(upper, 1.005 * most);
}

// puma560 has 23 box coordinates, too many for one second-order form: it runs over the 13 with
// the largest remainder shares of each box, on the face where the others sit at the centre
// (second_order_gradients' subset mode).
TEST(Certify, NBoxNearTheMaximumIsAboveEveryValueInsideItWithTheSecondOrderFormOnASubset) {
  const Spec spec = load_spec(test::source_path("specs/puma560.yaml"));
  EXPECT_GE(check_n_boxes_near_the_maximum(spec, 0.05, {LemmaVariant::Split}, {0.01, 0.03, 0.1}), 2);
}

// The second-order form's claim, checked directly: on an N box near the maximum, moving the box
// coordinates from the centre one at a time in the path's order, every step's difference quotient
// of n lies in the narrowed coefficient of its coordinate (the mean value theorem on the step).
// paper3dof runs the form over every box coordinate and e'; puma560 over the 13 box coordinates of
// largest remainder share, on the face where the others sit at the centre (subset mode).
namespace {
// One walk along co.path from the centre: each box coordinate in turn moved to a random point of
// its range. Returns the largest excess of a step's difference quotient of entries(z) (n's rows,
// or dD's entries row by row) over its coefficient co.lo/hi[e][k], less the double rounding of the
// two evaluations divided by the step (must be <= 0); `checked` counts the quotients.
template <class Entries>
double path_step_excess(const BoxCoefficients& co, Entries entries, std::mt19937& rng, int& checked) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = -1;
  std::vector<double> z = co.centre;
  std::vector<double> before = entries(z);
  for (int k : co.path) {
    const double zk = co.box_lo[k] + unit(rng) * (co.box_hi[k] - co.box_lo[k]);
    const double step = zk - co.centre[k];
    if (std::abs(step) < 1e-3 * (co.box_hi[k] - co.box_lo[k])) continue;
    z[k] = zk;
    const std::vector<double> after = entries(z);
    for (size_t e = 0; e < after.size(); ++e) {
      const double quotient = (after[e] - before[e]) / step;
      const double slack = 1e-12 * (1 + std::abs(after[e]) + std::abs(before[e])) / std::abs(step);
      worst = std::max(worst, std::max(co.lo[e][k] - quotient, quotient - co.hi[e][k]) - slack);
      ++checked;
    }
    before = after;
  }
  return worst;
}

void check_path_coefficients(const Spec& spec, double t_beta, const std::vector<double>& halves) {
  const NearMaximum nm(spec, t_beta, LemmaVariant::Split, BoundKind::N);
  const DisturbanceProblem& pr = nm.pr;
  const int n = pr.n;
  const BoundTask& task = nm.task;
  const BoundResult& sampled = nm.sampled;
  const SearchSpace& space = nm.space;
  const ArgmaxBoxes& at = nm.at;
  const int cell = at.cell;
  const double t_lo = at.t_lo, t_hi = at.t_hi;
  std::vector<double> x(pr.dimension(), 0.0);
  DisturbanceEvaluator ev(pr);
  std::mt19937 rng(5);
  for (double half : halves) {
    std::vector<double> lo, hi;
    at.box(space, half, lo, hi);
    const BoxCoefficients co = certify_box_coefficients(task, cell, lo, hi, sampled.value, 1.05 * sampled.value);
    ASSERT_FALSE(co.path.empty()) << "half-width " << half << ": the second-order form did not run";
    auto n_at = [&](const std::vector<double>& z) {
      space.to_full(z.data(), t_lo, t_hi, x.data());
      const VecN v = ev.evaluate(x.data(), cell, true).n;
      return std::vector<double>(v.data(), v.data() + n);
    };
    int checked = 0;
    double worst = -1;
    for (int trial = 0; trial < 300; ++trial) worst = std::max(worst, path_step_excess(co, n_at, rng, checked));
    EXPECT_GT(checked, 1000) << "half-width " << half;
    EXPECT_LE(worst, 0.0) << "half-width " << half << ": a step's difference quotient outside its coefficient";
  }
}
}  // namespace

// Where the second-order form runs: on boxes whose parent's bound is within 1.5 times the lower
// bound, or 3 times on arms with more box coordinates than one form takes (puma560: the subset
// mode). certify_box_coefficients' path is empty where it did not run.
TEST(Certify, SecondOrderGateIsWiderOnLongChains) {
  for (const char* robot : {"specs/paper3dof.yaml", "specs/puma560.yaml"}) {
    const NearMaximum nm(load_spec(test::source_path(robot)), 0.05, LemmaVariant::Split, BoundKind::N);
    std::vector<double> lo, hi;
    nm.at.box(nm.space, 0.03, lo, hi);
    const bool long_chain = std::string(robot).find("puma560") != std::string::npos;
    auto ran = [&](double ratio) {
      const double v = nm.sampled.value;
      return !certify_box_coefficients(nm.task, nm.at.cell, lo, hi, v, ratio * v).path.empty();
    };
    EXPECT_TRUE(ran(1.4)) << robot;
    EXPECT_EQ(ran(2.5), long_chain) << robot;
    EXPECT_FALSE(ran(3.5)) << robot;
  }
}

// N_inf on a 6-joint arm (puma560): no exact sign form there (it needs n <= 4 and e' in the
// second-order form), so the sign enumeration with the plain and the s-structured forms bounds it,
// on the narrowed gradients of the second-order form's subset mode.
TEST(Certify, NinfBoxNearTheMaximumIsAboveEveryValueInsideItOnASixJointArm) {
  const Spec spec = load_spec(test::source_path("specs/puma560.yaml"));
  EXPECT_GE(check_n_boxes_near_the_maximum(spec, 0.05, {LemmaVariant::Split}, {0.01, 0.03, 0.1, 0.3}, BoundKind::N_inf), 2);
}

TEST(Certify, SecondOrderPathCoefficientsHoldEveryStepsDifferenceQuotient) {
  check_path_coefficients(load_spec(test::source_path("specs/paper3dof.yaml")), 0.05, {0.02, 0.1});
}

TEST(Certify, SecondOrderPathCoefficientsOnASubsetHoldEveryStepsDifferenceQuotient) {
  check_path_coefficients(load_spec(test::source_path("specs/puma560.yaml")), 0.05, {0.01, 0.05});
}

// M and M_inf run the same second-order form over every box coordinate (paper3dof: t, e, five
// parameter errors, payload) near the lower bound. Two claims, checked on M boxes near the
// maximum: (1) the path's coefficients, which the forms centred at the box centre use: moving the
// coordinates from the centre one at a time in the path's order, every step's difference quotient
// of dD lies in its coordinate's coefficient; (2) the gradient enclosures matrix_norm_monotone and
// M_inf's slope form use hold at every point of the box: the quotient between two points that
// differ in one coordinate only, both anywhere in the box, lies in them. The path's coefficients
// are not such enclosures (their Hessian terms are the earlier steps' and half the own one): the
// test also asserts that some of those quotients fall outside them, so (2) is not vacuous.
TEST(Certify, MatrixSecondOrderCoefficientsHoldTheirDifferenceQuotients) {
  for (const LemmaVariant variant : {LemmaVariant::Split, LemmaVariant::Tight}) {
    const NearMaximum nm(load_spec(test::source_path("specs/paper3dof.yaml")), 0.05, variant, BoundKind::M);
    const DisturbanceProblem& pr = nm.pr;
    const int n = pr.n;
    const double t_lo = nm.at.t_lo, t_hi = nm.at.t_hi;
    std::vector<double> x(pr.dimension(), 0.0);
    DisturbanceEvaluator ev(pr);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto dD_at = [&](const std::vector<double>& z) {  // dD's entries row by row (BoxCoefficients' rows)
      nm.space.to_full(z.data(), t_lo, t_hi, x.data());
      const MatN d = ev.evaluate(x.data(), nm.at.cell, false).dD;
      std::vector<double> out(static_cast<size_t>(n) * n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) out[static_cast<size_t>(i) * n + j] = d(i, j);
      return out;
    };
    long outside_path = 0;
    for (double half : {0.03, 0.1}) {
      std::vector<double> lo, hi;
      nm.at.box(nm.space, half, lo, hi);
      const double v = nm.sampled.value;
      // parent just above the lower bound: the form runs (its gate is the tolerance's excess)
      const BoxCoefficients co = certify_box_coefficients(nm.task, nm.at.cell, lo, hi, v, v * (1 + 1e-4));
      ASSERT_FALSE(co.path.empty()) << "half-width " << half << ": the second-order form did not run";
      ASSERT_EQ(co.lo.size(), static_cast<size_t>(n * n));
      ASSERT_EQ(co.grad_lo.size(), static_cast<size_t>(n * n));
      const int m = static_cast<int>(co.centre.size());
      double worst_path = -1, worst_box = -1;
      int checked = 0, path_checked = 0;  // (2)'s quotients; (1)'s
      for (int trial = 0; trial < 200; ++trial) {
        // (1) along the path from the centre
        worst_path = std::max(worst_path, path_step_excess(co, dD_at, rng, path_checked));
        // (2) two points anywhere in the box, one coordinate apart
        std::vector<double> a(m), b;
        for (int j = 0; j < m; ++j) a[j] = co.box_lo[j] + unit(rng) * (co.box_hi[j] - co.box_lo[j]);
        for (int k : co.path) {
          b = a;
          b[k] = co.box_lo[k] + unit(rng) * (co.box_hi[k] - co.box_lo[k]);
          const double step = b[k] - a[k];
          if (std::abs(step) < 1e-2 * (co.box_hi[k] - co.box_lo[k])) continue;
          const std::vector<double> fa = dD_at(a), fb = dD_at(b);
          for (int e = 0; e < n * n; ++e) {
            const double q = (fb[e] - fa[e]) / step;
            const double sl = 1e-12 * (1 + std::abs(fa[e]) + std::abs(fb[e])) / std::abs(step);
            worst_box = std::max(worst_box, std::max(co.grad_lo[e][k] - q, q - co.grad_hi[e][k]) - sl);
            if (q < co.lo[e][k] - sl || q > co.hi[e][k] + sl) ++outside_path;
            ++checked;
          }
        }
      }
      EXPECT_GT(checked, 1000) << "half-width " << half;
      EXPECT_LE(worst_path, 0.0) << "half-width " << half << ": a path step's quotient outside its coefficient";
      EXPECT_LE(worst_box, 0.0) << "half-width " << half << ": a quotient outside the box's gradient enclosure";
    }
    EXPECT_GT(outside_path, 0) << "the path's coefficients held every quotient of the box: (2) tests nothing";
  }
}

// With that form the tight variant's M without payload converges at 10 ms too, on its margin
// 1 - M (20 417 boxes from analyze's sampled lower bound, 21 December 2026; without it 0.446 %
// after 40 000 boxes, so this test fails with CertifyOptions::second_order_matrix off), and stays
// above every sampled value of every cell.
TEST(Certify, Paper3dofTightMAt10msConvergesWithTheMatrixSecondOrderFormAboveEverySampledValue) {
  check_against_scan("specs/paper3dof.yaml", LemmaVariant::Tight, BoundKind::M, 0.01, 0.0, 1e9, true, 40000, 20000);
}

// The paper variant covers every configuration (e over [-pi, pi]^n): M and M_inf are bounded
// on one tree of configuration boxes for every held sample at once, dD resampled to each
// cell's D^_d (run_torus). Per cell, the upper bound is above a dense scan of that cell's set
// (random t in the cell, e anywhere on the torus, parameters at corners and inside, every
// payload), so resampling to the wrong D^_d shows; overall it converges to the tolerance,
// and a lower point it reports is a point of the set with that value.
TEST(Certify, PaperVariantMOverEveryConfigurationIsAboveEachCellsScanAndConverges) {
  Spec spec = load_spec(test::source_path("specs/planar2.yaml"));
  // The elbow from folded to straight: D^_d moves far, and the largest M is in the last cells,
  // so resampling every cell to the first one's D^_d would not reach it.
  spec.trajectory.q_init << 0.5, 2.5;
  spec.trajectory.q_final << 0.0, 0.0;
  const LemmaConstants L = compute_lemma(spec.gains.kv, spec.gains.kp);
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.25);
  const int n = pr.n;
  for (BoundKind kind : {BoundKind::M, BoundKind::M_inf}) {
    const BoundTask task = make_task(pr, L, LemmaVariant::Paper, kind, spec.gains.gamma);
    const BoundResult sampled = compute_bound(task);
    CertifyOptions opt;
    opt.max_boxes = 400000;
    const CertifiedBound conv = certify_bound(task, sampled.value, opt);
    ASSERT_EQ(conv.status, "converged") << to_string(kind) << ": " << conv.reason;
    EXPECT_LE(conv.upper, (1 + opt.tol) * conv.lower);
    EXPECT_GE(conv.upper, sampled.value);
    // A cell settles once its bound is within the tolerance of the overall lower bound, so its
    // recorded bound can be anywhere below that: with a tolerance of 1e-6 each cell is refined
    // until its bound is below the lower bound, far enough to be checked against its own scan.
    opt.tol = 1e-6;
    opt.max_boxes = 20000;
    const CertifiedBound c = certify_bound(task, sampled.value, opt);
    EXPECT_GE(c.upper, sampled.value);
    EXPECT_GE(c.upper, conv.lower);
    ASSERT_EQ(static_cast<int>(c.cells.size()), pr.samples());
    DisturbanceEvaluator ev(pr);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1), sym(-1, 1);
    std::vector<double> x(pr.dimension(), 0.0), scan(pr.samples(), 0.0);
    for (int j = 0; j < 40000; ++j) {
      const int k = j % pr.samples();
      x[0] = c.cells[k].t_lo + u(rng) * (c.cells[k].t_hi - c.cells[k].t_lo);
      for (int i = 0; i < n; ++i) x[1 + i] = sym(rng) * kPi;
      for (int p = 0; p < pr.p; ++p) {
        const double b = pr.uncertainty.parameters[p].bound;
        x[1 + 3 * n + p] = j % 3 ? (sym(rng) > 0 ? b : -b) : sym(rng) * b;
      }
      x[1 + 3 * n + pr.p] = pr.uncertainty.payload_min + (j % 2 ? 1.0 : u(rng)) *
                                                             (pr.uncertainty.payload_max - pr.uncertainty.payload_min);
      const DisturbanceValue& v = ev.evaluate(x.data(), k, false);
      scan[k] = std::max(scan[k], kind == BoundKind::M ? v.norm_dD : v.sum_dD);
    }
    double lo = scan[0], hi = scan[0];
    for (int k = 0; k < pr.samples(); ++k) {
      EXPECT_GE(c.cells[k].upper, scan[k]) << to_string(kind) << " cell " << k;
      EXPECT_LE(c.cells[k].lower, c.cells[k].upper) << to_string(kind) << " cell " << k;
      lo = std::min(lo, scan[k]), hi = std::max(hi, scan[k]);
    }
    EXPECT_GT(hi, 1.1 * lo) << "the cells' maxima differ (the per-cell check is not vacuous)";
    if (!c.lower_x.empty()) {
      for (int i = 0; i < n; ++i) EXPECT_LE(std::fabs(c.lower_x[1 + i]), kPi);
      const DisturbanceValue& v = ev.evaluate(c.lower_x.data(), c.lower_sample, false);
      EXPECT_NEAR(kind == BoundKind::M ? v.norm_dD : v.sum_dD, c.lower, 1e-12 * c.lower);
    }
  }
}
}  // namespace
}  // namespace cdcsynth

namespace {
// A 6-joint arm: the N bound has far more free coordinates (t, e, the parameters) than
// joints. The linear part's n x m matrices once had kMaxDof columns at most, and the
// certifier wrote past them on the stack (analyze specs/puma560.yaml crashed; ASan reports
// the overflow). The bound must now come back, above the sampled value.
TEST(Certify, ASixJointArmsNBoundWithManyFreeCoordinates) {
  const cdcsynth::Spec spec = cdcsynth::load_spec(cdcsynth::test::source_path("specs/puma560.yaml"));
  ASSERT_EQ(spec.dof(), 6u);
  ASSERT_FALSE(spec.robot.has_drive_train());
  const cdcsynth::LemmaConstants L = cdcsynth::compute_lemma(spec.gains.kv, spec.gains.kp);
  const cdcsynth::DisturbanceProblem pr = cdcsynth::make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  for (cdcsynth::LemmaVariant v : {cdcsynth::LemmaVariant::Split, cdcsynth::LemmaVariant::Tight}) {
    cdcsynth::BoundTask task;
    task.problem = &pr;
    // A small gamma, so that boxes soon prove D positive definite and reach the linear part.
    const double gamma = 1e-3;
    task.neighbourhood = cdcsynth::neighbourhood(L, v, false, gamma);
    task.gamma = gamma;
    task.kind = cdcsynth::BoundKind::N;
    task.budget = 300;
    const cdcsynth::BoundResult sampled = cdcsynth::compute_bound(task);
    cdcsynth::CertifyOptions o;
    o.max_boxes = 500;
    const cdcsynth::CertifiedBound c = cdcsynth::certify_bound(task, sampled.value, o);
    EXPECT_NE(c.status, "unsupported") << c.reason;
    // Both reach the linear part's block bound within this budget (without the fix the test
    // crashed there, rc 139, checked) and prove a finite bound in it (measured: split 628,
    // tight 891 rad/s^2 against about 28 found). Before D's enclosures lost the parallel-axis
    // cancellation and the weighted preconditioner was built on the centre, neither had a
    // finite bound within 2000 boxes.
    EXPECT_GE(c.boxes, o.max_boxes);
    EXPECT_TRUE(std::isfinite(c.upper)) << cdcsynth::to_string(v) << ": no finite bound in " << c.boxes << " boxes";
    EXPECT_GE(c.upper, sampled.value) << cdcsynth::to_string(v);
  }
}
}  // namespace

#include "../src/analysis/certify_norm.hpp"

namespace {
// The M bound's affine part (matrix_affine_upper): max ||A0 + sum_k w_k r_k J_k||_2 over the
// box is attained at a vertex (the norm is convex), so enumerating the 2^m vertices gives the
// exact maximum. The bound must be at or above it always, and its excess must be of second
// order in r: with r ten times smaller the excess falls about a hundredfold (first order, as
// the triangle inequality ||A0|| + ||sum |J_k| r_k|| is, would give tenfold).
struct AffineCase {
  cdcsynth::MatN A0;
  std::vector<cdcsynth::MatN> J;
  std::vector<double> r;
};
double vertex_maximum(const AffineCase& c, double f) {
  const int m = static_cast<int>(c.J.size());
  double best = 0;
  for (long p = 0; p < (1L << m); ++p) {
    cdcsynth::MatN A = c.A0;
    for (int k = 0; k < m; ++k) A += ((p >> k) & 1 ? 1.0 : -1.0) * f * c.r[k] * c.J[k];
    best = std::max(best, Eigen::JacobiSVD<cdcsynth::MatN>(A).singularValues()(0));
  }
  return best;
}
TEST(Certify, MatrixAffineUpperIsAboveTheVertexMaximumAndSecondOrderClose) {
  std::mt19937 rng(17);
  std::normal_distribution<double> nd;
  int second_order = 0, trials = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 1 + trial % 6, m = 1 + trial % 7;
    AffineCase c{cdcsynth::MatN(n, n), std::vector<cdcsynth::MatN>(m, cdcsynth::MatN(n, n)), std::vector<double>(m)};
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) c.A0(i, j) = nd(rng);
    for (int k = 0; k < m; ++k) {
      c.r[k] = (trial % 2 ? 0.01 : 0.3) * (0.5 + std::abs(nd(rng)));
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) c.J[k](i, j) = nd(rng);
    }
    std::vector<double> sign(m), smear(m);
    double excess[2];
    for (int s = 0; s < 2; ++s) {
      const double f = s == 0 ? 1.0 : 0.1;
      std::vector<double> rs(m);
      for (int k = 0; k < m; ++k) rs[k] = f * c.r[k];
      const double ub = cdcsynth::matrix_affine_upper(c.A0, c.J, rs.data(), sign.data(), smear.data());
      const double best = vertex_maximum(c, f);
      EXPECT_GE(ub, best) << trial;
      cdcsynth::MatN A = c.A0;  // the vertex the bound names is feasible: at most the maximum
      for (int k = 0; k < m; ++k) A += sign[k] * rs[k] * c.J[k];
      EXPECT_LE(Eigen::JacobiSVD<cdcsynth::MatN>(A).singularValues()(0), best * (1 + 1e-12)) << trial;
      excess[s] = ub - best;
    }
    const Eigen::JacobiSVD<cdcsynth::MatN> s0(c.A0);
    if (trial % 2 && n > 1 && s0.singularValues()(0) > 1.2 * s0.singularValues()(1)) {
      ++trials;
      second_order += excess[1] <= 0.03 * excess[0] + 1e-12;
    }
  }
  EXPECT_GE(trials, 20);
  EXPECT_EQ(second_order, trials);
}

// The same with a ball: z_k = c_k + w_k r_k, the first b coordinates also in the unit ball
// sum z_k^2 <= 1, the box about a point near its sphere (where the set's corner is cut off).
// ||A(z)||_2 is convex, so its maximum over box and ball is at a vertex in the others and, in
// the ball's coordinates, at a vertex of the box inside the ball or on the sphere: sampled
// there, then a random ascent. The bound must be above all of it; and the ball must make it
// smaller on some cases (else the ball's part does nothing). It wins where q = (x^T F_k x)_B is
// near the sphere's outward normal at the centre, as at a maximum on the sphere: 11 of these
// 120 random cases.
TEST(Certify, MatrixAffineUpperWithABallIsAboveEveryValueOverTheBoxInTheBall) {
  std::mt19937 rng(23);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(-1, 1);
  int smaller = 0;
  const int cases = 120;
  for (int trial = 0; trial < cases; ++trial) {
    const int n = 1 + trial % 4, m = 2 + trial % 5, b = std::min(3, m);
    AffineCase c{cdcsynth::MatN(n, n), std::vector<cdcsynth::MatN>(m, cdcsynth::MatN(n, n)), std::vector<double>(m)};
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) c.A0(i, j) = nd(rng);
    std::vector<double> centre(m, 0.0), lo(m), hi(m);
    double norm = 0;
    for (int k = 0; k < b; ++k) centre[k] = nd(rng), norm += centre[k] * centre[k];
    const double radius = 0.8 + 0.2 * std::abs(u(rng));
    for (int k = 0; k < m; ++k) {
      if (k < b) centre[k] *= radius / std::sqrt(norm);
      c.r[k] = (trial % 2 ? 0.03 : 0.2) * (0.5 + std::abs(nd(rng)));
      lo[k] = centre[k] - c.r[k], hi[k] = centre[k] + c.r[k];
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) c.J[k](i, j) = nd(rng);
    }
    const std::vector<std::vector<int>> balls{[&] { std::vector<int> v(b); for (int k = 0; k < b; ++k) v[k] = k; return v; }()};
    std::vector<double> sign(m), smear(m);
    const double ub = cdcsynth::matrix_affine_upper(c.A0, c.J, c.r.data(), sign.data(), smear.data(), &balls, centre.data());
    const double ub_box = cdcsynth::matrix_affine_upper(c.A0, c.J, c.r.data(), sign.data(), smear.data());
    smaller += ub < ub_box * (1 - 1e-6);
    auto value = [&](const std::vector<double>& z) {
      cdcsynth::MatN A = c.A0;
      for (int k = 0; k < m; ++k) A += (z[k] - centre[k]) * c.J[k];
      return Eigen::JacobiSVD<cdcsynth::MatN>(A).singularValues()(0);
    };
    auto inside = [&](const std::vector<double>& z) {
      double s2 = 0;
      for (int k = 0; k < m; ++k)
        if (z[k] < lo[k] || z[k] > hi[k]) return false;
      for (int k = 0; k < b; ++k) s2 += z[k] * z[k];
      return s2 <= 1;
    };
    double best = -1;
    std::vector<double> z(m), zbest;
    for (int p = 0; p < 3000; ++p) {
      for (int k = b; k < m; ++k) z[k] = u(rng) < 0 ? lo[k] : hi[k];
      if (p % 2) {  // the ball's part on the sphere
        double s2 = 0;
        for (int k = 0; k < b; ++k) z[k] = centre[k] + c.r[k] * u(rng), s2 += z[k] * z[k];
        for (int k = 0; k < b; ++k) z[k] /= std::sqrt(s2);
      } else {
        for (int k = 0; k < b; ++k) z[k] = u(rng) < 0 ? lo[k] : hi[k];
      }
      if (!inside(z)) continue;
      const double v = value(z);
      if (v > best) best = v, zbest = z;
    }
    for (int step = 0; step < 2000 && !zbest.empty(); ++step) {
      z = zbest;
      for (int k = 0; k < m; ++k) z[k] = std::min(hi[k], std::max(lo[k], z[k] + 0.05 * c.r[k] * nd(rng)));
      double s2 = 0;
      for (int k = 0; k < b; ++k) s2 += z[k] * z[k];
      if (s2 > 1)
        for (int k = 0; k < b; ++k) z[k] /= std::sqrt(s2) * (1 + 1e-15);
      if (!inside(z)) continue;
      const double v = value(z);
      if (v > best) best = v, zbest = z;
    }
    if (best < 0) continue;  // no point of the set found in this box
    EXPECT_GE(ub, best) << trial;
  }
  EXPECT_GE(smaller, 5);
}

// matrix_norm_monotone on affine families A(z) = A0 + sum_k (z_k - c_k) J_k + rho(z) (|rho| <=
// Rm entrywise, the derivative in z_k within J_k +- RG_k): where it names a direction, f(z) =
// ||A(z)||_2 must move that way along z_k at every point, checked on 40 random points and 8
// steps each, with rho a random member; and it must name one often (else it proves nothing).
TEST(Certify, MatrixNormMonotoneOnlyNamesDirectionsTheNormMovesIn) {
  std::mt19937 rng(29);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(-1, 1);
  int named = 0, checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + trial % 4, m = 1 + trial % 5;
    cdcsynth::MatN A0(n, n), Rm = cdcsynth::MatN::Zero(n, n), P(n, n);
    std::vector<cdcsynth::MatN> J(m, cdcsynth::MatN(n, n)), RG(m, cdcsynth::MatN::Zero(n, n)), H(m, cdcsynth::MatN(n, n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A0(i, j) = nd(rng) + (i == 0 && j == 0 ? 3.0 : 0.0);  // a simple top value
    std::vector<double> r(m);
    const double scale = trial % 3 == 0 ? 0.3 : 0.05;
    for (int k = 0; k < m; ++k) {
      r[k] = 0.5 + 0.5 * std::abs(u(rng));
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) J[k](i, j) = scale * nd(rng), H[k](i, j) = 0.002 * nd(rng);
    }
    // rho(z) = sum_k (z_k - c_k)^2 H_k / 2 + P: its z_k-derivative (z_k - c_k) H_k lies in +- r_k |H_k|.
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        P(i, j) = 0.001 * u(rng);
        Rm(i, j) = 0.001;
        for (int k = 0; k < m; ++k) Rm(i, j) += 0.5 * r[k] * r[k] * std::abs(H[k](i, j)), RG[k](i, j) = r[k] * std::abs(H[k](i, j));
      }
    std::vector<int> dir(m);
    cdcsynth::matrix_norm_monotone(A0, J, RG, r.data(), Rm, dir.data());
    auto f = [&](const std::vector<double>& w) {
      cdcsynth::MatN A = A0 + P;
      for (int k = 0; k < m; ++k) A += w[k] * J[k] + 0.5 * w[k] * w[k] * H[k];
      return Eigen::JacobiSVD<cdcsynth::MatN>(A).singularValues()(0);
    };
    for (int k = 0; k < m; ++k) {
      if (dir[k] == 0) continue;
      ++named;
      for (int p = 0; p < 40; ++p) {
        std::vector<double> w(m);
        for (int l = 0; l < m; ++l) w[l] = r[l] * u(rng);
        w[k] = -r[k];
        double prev = f(w);
        for (int step = 1; step <= 8; ++step) {
          w[k] = -r[k] + 2 * r[k] * step / 8.0;
          const double now = f(w);
          EXPECT_GE(dir[k] * (now - prev), -1e-12) << trial << " k " << k;
          prev = now;
          ++checked;
        }
      }
    }
  }
  EXPECT_GE(named, 100);
  EXPECT_GE(checked, 10000);
}
}  // namespace

#include <filesystem>

#include "../src/analysis/certify_eval.hpp"
#include "cdcsynth/dynamics/algorithms.hpp"

namespace {
using cdcsynth::Interval;

bool inside_slack(const Interval& I, double v) {
  const double s = 1e-11 * (1 + std::fabs(v));
  return I.lo - s <= v && v <= I.hi + s;
}

// quadratic_pattern_upper (N_inf's quadratic part for one sign pattern) against a dense grid of
// the box [-1, 1]^n for n = 2..4 (where the vertex enumeration applies) with indefinite and
// negative definite matrices among them, whose maximum lies inside the box, not at a vertex.
TEST(Certify, QuadraticPatternUpperIsAboveTheGridMaximum) {
  using namespace cdcsynth;
  std::mt19937 rng(43);
  std::normal_distribution<double> nd;
  int below_magnitude_bound = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 3, entries = n;
    std::vector<MatNT<Interval>> N(entries, MatNT<Interval>(n, n));
    std::vector<MatN> mid(entries, MatN(n, n));
    std::vector<double> u(entries);
    for (int e = 0; e < entries; ++e) {
      u[e] = nd(rng) < 0 ? -1.0 : 1.0;
      const double shift = trial % 4 == 0 ? -2.0 : 0.0;  // a quarter: -u^T N z z^T definite one way
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
          mid[e](i, j) = mid[e](j, i) = nd(rng) + (i == j ? shift * u[e] : 0.0);
          N[e](i, j) = N[e](j, i) = Interval(mid[e](i, j) - 1e-3, mid[e](i, j) + 1e-3);
        }
    }
    const double bound = quadratic_pattern_upper(N, u.data()).hi;
    double magnitude_bound = 0;  // sum_j max(0, P_jj) + sum_{j != k} |P_jk| at the midpoints
    MatN P = MatN::Zero(n, n);
    for (int e = 0; e < entries; ++e) P -= u[e] * mid[e];
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) magnitude_bound += j == k ? std::max(0.0, P(j, j)) : std::fabs(P(j, k));
    const int g = 21;
    double grid = -1e300;
    std::vector<int> idx(n, 0);
    for (int c = 0; c < static_cast<int>(std::pow(g, n)); ++c) {
      VecN z(n);
      for (int j = 0, rest = c; j < n; ++j, rest /= g) z[j] = -1.0 + 2.0 * (rest % g) / (g - 1);
      grid = std::max(grid, z.dot(P * z));
    }
    EXPECT_GE(bound, grid - 1e-9) << trial;
    EXPECT_LE(bound, magnitude_bound + 0.01 * n * n) << trial;
    below_magnitude_bound += bound < magnitude_bound - 1e-6;
  }
  EXPECT_GE(below_magnitude_bound, 10);  // the vertices are tighter in many cases
}

// linear_quadratic_box_upper (N_inf's e' part: g^T t + t^T P t over the e' box, by cells) against
// a dense grid of [-1, 1]^n, n = 2..4, with definite, indefinite and negative definite P, whose
// maximum can lie at a vertex, on a face or inside: never below the grid's maximum, within the
// cells' second-order excess of it, and below the vertex bound max_v g^T v + quadratic (the
// linear part's best vertex plus the quadratic part's own bound) where the quadratic part is
// negative there.
TEST(Certify, LinearQuadraticBoxUpperIsAboveTheGridMaximumAndCloseToIt) {
  using namespace cdcsynth;
  std::mt19937 rng(47);
  std::normal_distribution<double> nd;
  int below_vertex_bound = 0;
  for (int trial = 0; trial < 90; ++trial) {
    const int n = 2 + trial % 3;
    const double shift = trial % 3 == 0 ? -3.0 : trial % 3 == 1 ? 3.0 : 0.0;
    MatN Pm(n, n);
    MatNT<Interval> P(n, n);
    std::vector<MatNT<Interval>> N(1, MatNT<Interval>(n, n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        Pm(i, j) = Pm(j, i) = nd(rng) + (i == j ? shift : 0.0);
        P(i, j) = P(j, i) = Interval(Pm(i, j) - 1e-6, Pm(i, j) + 1e-6);
        N[0](i, j) = N[0](j, i) = -P(i, j);  // quadratic_pattern_upper's P = -u N with u = 1
      }
    Interval g[kMaxDof];
    VecN gm(n);
    for (int a = 0; a < n; ++a) gm[a] = 2 * nd(rng), g[a] = Interval(gm[a] - 1e-6, gm[a] + 1e-6);
    const double one = 1.0;
    const double quadratic = quadratic_pattern_upper(N, &one).hi;
    const int cells = 4;
    const double bound = linear_quadratic_box_upper(g, P, quadratic, cells);
    const int G = 4 * cells * 2 + 1;  // the cells' corners and centres among the grid points
    double grid = -1e300;
    for (long c = 0; c < static_cast<long>(std::pow(G, n)); ++c) {
      VecN t(n);
      long rest = c;
      for (int j = 0; j < n; ++j, rest /= G) t[j] = -1.0 + 2.0 * static_cast<double>(rest % G) / (G - 1);
      grid = std::max(grid, gm.dot(t) + t.dot(Pm * t));
    }
    double vertex = -1e300, abs_sum = 0;
    for (int mask = 0; mask < (1 << n); ++mask) {
      double v = 0;
      for (int a = 0; a < n; ++a) v += (mask >> a & 1 ? 1.0 : -1.0) * gm[a];
      vertex = std::max(vertex, v + quadratic);
    }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) abs_sum += std::fabs(Pm(i, j));
    const double rho = 1.0 / cells;
    EXPECT_GE(bound, grid - 1e-9) << trial;
    // The excess over the true maximum is at most rho^2 (quadratic + sum |P_jk|) per cell; the
    // grid's spacing (1/16) adds at most a few hundredths of sum |P_jk|.
    EXPECT_LE(bound, grid + rho * rho * (quadratic + abs_sum) + 0.02 * abs_sum) << trial;
    below_vertex_bound += bound < vertex - 1e-3;
  }
  EXPECT_GE(below_vertex_bound, 20);  // the quadratic part's sign is used in many cases
}

// quadratic_face_upper (N_inf's quadratic part on the face of the e' box where the maximum of
// g^T t + t^T P t lies): for members g, P of the interval data, the maximum of g^T t + t^T P t over
// [-1, 1]^n (vertices, a grid for n <= 3, random points, coordinate ascent from many starts) is at
// most sum_a |g_a| + the bound, for n = 2..6, with P definite either way or indefinite and g from
// small (the maximiser inside the box) to large (at a vertex). Where g is large the bound keeps
// P's negative diagonal, so it is below quadratic_pattern_upper's magnitude bound there.
TEST(Certify, QuadraticFaceUpperBoundsTheQuadraticPartOnTheMaximisersFace) {
  using namespace cdcsynth;
  std::mt19937 rng(53);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int below_magnitude = 0, interior = 0;
  for (int trial = 0; trial < 240; ++trial) {
    const int n = 2 + trial % 5;
    const double shift = trial % 3 == 0 ? -3.0 : trial % 3 == 1 ? 2.0 : 0.0;
    const double gscale = (trial / 3) % 4 == 0 ? 0.3 : (trial / 3) % 4 == 1 ? 3.0 : (trial / 3) % 4 == 2 ? 10.0 : 30.0;
    MatN Pm(n, n), Pr(n, n);
    MatNT<Interval> P(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        Pm(i, j) = Pm(j, i) = nd(rng) + (i == j ? shift : 0.0);
        Pr(i, j) = Pr(j, i) = 0.05 * unit(rng);
        P(i, j) = P(j, i) = Interval(Pm(i, j) - Pr(i, j), Pm(i, j) + Pr(i, j));
      }
    Interval slope[kMaxDof];
    VecN gm(n), gr(n);
    for (int a = 0; a < n; ++a) {
      gm[a] = gscale * nd(rng), gr[a] = 0.1 * unit(rng) * gscale;
      slope[a] = Interval(gm[a] - gr[a], gm[a] + gr[a]);
    }
    const double bound = quadratic_face_upper(P, slope).hi;
    double magnitude = 0;  // quadratic_pattern_upper's first bound, on the interval data
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) magnitude += j == k ? std::max(0.0, P(j, j).hi) : P(j, k).mag();
    EXPECT_LE(bound, magnitude + 1e-9) << trial;
    below_magnitude += bound < magnitude - 1e-3;
    for (int member = 0; member < 4; ++member) {
      // a member of the data: the ends half of the time
      MatN X = Pm;
      VecN g = gm;
      for (int i = 0; i < n; ++i) {
        g[i] += gr[i] * (member % 2 ? (unit(rng) < 0.5 ? -1 : 1) : 2 * unit(rng) - 1);
        for (int j = 0; j <= i; ++j) {
          const double d = Pr(i, j) * (member % 2 ? (unit(rng) < 0.5 ? -1 : 1) : 2 * unit(rng) - 1);
          X(i, j) += d;
          if (j != i) X(j, i) += d;
        }
      }
      auto f = [&](const VecN& t) { return g.dot(t) + t.dot(X * t); };
      double most = -1e300;
      VecN best(n);
      auto consider = [&](const VecN& t) {
        const double v = f(t);
        if (v > most) most = v, best = t;
      };
      for (int mask = 0; mask < (1 << n); ++mask) {
        VecN t(n);
        for (int a = 0; a < n; ++a) t[a] = mask >> a & 1 ? 1.0 : -1.0;
        consider(t);
      }
      if (n <= 3) {
        const int G = 41;
        for (long c = 0; c < static_cast<long>(std::pow(G, n)); ++c) {
          VecN t(n);
          long rest = c;
          for (int j = 0; j < n; ++j, rest /= G) t[j] = -1.0 + 2.0 * static_cast<double>(rest % G) / (G - 1);
          consider(t);
        }
      }
      // coordinate ascent (f is quadratic in each t_a: its maximum on [-1, 1] in closed form)
      for (int start = 0; start < 40; ++start) {
        VecN t(n);
        for (int a = 0; a < n; ++a) t[a] = start == 0 ? best[a] : 2 * unit(rng) - 1;
        for (int sweep = 0; sweep < 60; ++sweep)
          for (int a = 0; a < n; ++a) {
            // f along t_a: X_aa t_a^2 + (g_a + 2 sum_{b != a} X_ab t_b) t_a + const
            double lin = g[a];
            for (int b = 0; b < n; ++b)
              if (b != a) lin += 2 * X(a, b) * t[b];
            double cand[3] = {-1.0, 1.0, 0.0};
            int nc = 2;
            if (X(a, a) < 0) cand[nc++] = std::clamp(-lin / (2 * X(a, a)), -1.0, 1.0);
            double bv = -1e300, bt = t[a];
            for (int c = 0; c < nc; ++c) {
              const double v = X(a, a) * cand[c] * cand[c] + lin * cand[c];
              if (v > bv) bv = v, bt = cand[c];
            }
            t[a] = bt;
          }
        consider(t);
      }
      double linear = 0;
      for (int a = 0; a < n; ++a) linear += std::fabs(g[a]);
      EXPECT_GE(linear + bound, most - 1e-9 * (1 + std::fabs(most))) << trial << " member " << member;
      bool inside = false;
      for (int a = 0; a < n; ++a) inside = inside || std::fabs(best[a]) < 1 - 1e-6;
      interior += inside;
    }
  }
  EXPECT_GE(below_magnitude, 40);  // the negative diagonal kept on the fixed coordinates
  EXPECT_GE(interior, 40);         // and maximisers off the vertices, where nothing may be fixed
}

// symmetric_eigen_range (the N bound's quadratic part over the e'-ball: radius^2 times
// [min(0, lambda_min), max(0, lambda_max)]): on random symmetric interval matrices, every
// eigenvalue of sampled symmetric members lies inside, and the ends are within Weyl's
// ||rad||_2 of mid's extreme eigenvalues (plus rounding), so the range is not a norm bound.
TEST(Certify, SymmetricEigenRangeEnclosesEveryMembersSpectrum) {
  using namespace cdcsynth;
  std::mt19937 rng(41);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(-1, 1);
  int one_sided = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 6;
    MatN M(n, n), R(n, n);
    const double shift = trial % 3 == 0 ? 3.0 : 0.0;  // a third definite: one end of the range is far from 0
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        M(i, j) = M(j, i) = nd(rng) + (i == j ? shift : 0.0);
        R(i, j) = R(j, i) = 0.01 * std::fabs(nd(rng));
      }
    MatNT<Interval> A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = Interval(M(i, j) - R(i, j), M(i, j) + R(i, j));
    const Interval range = symmetric_eigen_range(A);
    const Eigen::SelfAdjointEigenSolver<MatN> mid(M, Eigen::EigenvaluesOnly);
    const double rad = R.norm();  // Frobenius >= spectral
    EXPECT_GE(range.lo, mid.eigenvalues()(0) - rad - 1e-9) << trial;
    EXPECT_LE(range.hi, mid.eigenvalues()(n - 1) + rad + 1e-9) << trial;
    one_sided += range.lo > 0;
    for (int s = 0; s < 50; ++s) {
      MatN X = M;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
          const double d = R(i, j) * (s % 2 ? (u(rng) < 0 ? -1 : 1) : u(rng));
          X(i, j) += d;
          if (j != i) X(j, i) += d;
        }
      const Eigen::SelfAdjointEigenSolver<MatN> es(X, Eigen::EigenvaluesOnly);
      ASSERT_GE(es.eigenvalues()(0), range.lo) << trial;
      ASSERT_LE(es.eigenvalues()(n - 1), range.hi) << trial;
    }
  }
  EXPECT_GE(one_sided, 30);  // the definite third: a norm bound would never give lo > 0
}

// The two enclosures the N bound's structured e' part rests on, on random boxes of every
// shipped robot without a drive train, against point evaluations of the double code:
// - edot_coefficient: the coefficient A of e' in (34), column j = (n(e' = +s_j e_j) -
//   n(e' = -s_j e_j)) / 2 exactly (n is quadratic in e'); its value enclosure on the box and
//   its mean-value form A(c) + sum_k G_k (x_k - c_k) must contain it;
// - quadratic_velocity_ball: D^-1 Gamma(q)[w, w] for w = scale .* z, ||z|| <= radius;
// - quadratic_pattern_upper (N_inf): -u^T D^-1 Gamma(q)[S z, S z] over the box |z_j| <= 1, every sign pattern u.
TEST(Certify, EdotCoefficientAndQuadraticBallEncloseThePointValues) {
  using namespace cdcsynth;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd;
  int robots = 0;
  for (const auto& f : std::filesystem::directory_iterator(test::source_path("specs"))) {
    if (f.path().extension() != ".yaml") continue;
    const Spec spec = load_spec(f.path().string());
    if (spec.robot.has_drive_train()) continue;
    ++robots;
    const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
    const int n = pr.n, dim = pr.dimension();
    ASSERT_LE(dim, 48);
    DisturbanceEvaluator ev(pr);
    DisturbanceEnclosure<FirstOrder<48>> fo(pr);
    DisturbanceEnclosure<Interval> centre(pr);
    VecN scale(n);
    for (int i = 0; i < n; ++i) scale[i] = 0.1 + 0.2 * u(rng);
    const double radius = 0.8;
    for (int box = 0; box < 3; ++box) {
      const int k = static_cast<int>(u(rng) * (pr.samples() - 1));
      std::vector<double> lo(dim, 0.0), hi(dim, 0.0);  // e' and s held at 0, as in the boxes
      lo[0] = k * pr.tbeta, hi[0] = std::min((k + 1) * pr.tbeta, pr.duration);
      for (int i = 0; i < n; ++i) {
        const double c = 0.01 * (2 * u(rng) - 1);
        lo[1 + i] = c - 0.005, hi[1 + i] = c + 0.005;
      }
      for (int j = 0; j < pr.p; ++j) {
        const double b = pr.uncertainty.parameters[j].bound, a = -b + 1.8 * b * u(rng);
        lo[1 + 3 * n + j] = a, hi[1 + 3 * n + j] = a + 0.2 * b;
      }
      const double p0 = pr.uncertainty.payload_min, pw = pr.uncertainty.payload_max - p0;
      lo[dim - 1] = p0 + 0.9 * pw * u(rng), hi[dim - 1] = lo[dim - 1] + 0.1 * pw;
      std::vector<FirstOrder<48>> F(dim);
      std::vector<Interval> C(dim);
      std::vector<double> c(dim), rad(dim);
      for (int j = 0; j < dim; ++j) {
        F[j] = FirstOrder<48>::variable(Interval(lo[j], hi[j]), j);
        c[j] = 0.5 * (lo[j] + hi[j]);
        C[j] = Interval(c[j]);
        rad[j] = std::max(hi[j] - c[j], c[j] - lo[j]) * (1 + 1e-15);
      }
      ASSERT_TRUE(centre.evaluate(C.data(), k, true));
      ASSERT_TRUE(fo.evaluate(F.data(), k, true, &centre, rad.data(), dim)) << f.path();
      MatNT<Interval> Ac;
      MatNT<FirstOrder<48>> Ab;
      centre.edot_coefficient(scale, Ac);
      fo.edot_coefficient(scale, Ab, &centre);  // as bound() calls it: its solves narrowed by the centre's
      VecNT<Interval> ball(n);
      ASSERT_TRUE(fo.quadratic_velocity_ball(scale, radius, ball));
      std::vector<MatNT<Interval>> qm;  // the N_inf bound's per-pattern quadratic part
      ASSERT_TRUE(fo.quadratic_velocity_matrices(scale, qm));
      std::vector<double> pattern_upper(1 << n);
      for (int p = 0; p < (1 << n); ++p) {
        std::vector<double> u(n);
        for (int i = 0; i < n; ++i) u[i] = (p >> i) & 1 ? 1.0 : -1.0;
        pattern_upper[p] = quadratic_pattern_upper(qm, u.data()).hi;
      }
      for (int p = 0; p < 300; ++p) {
        std::vector<double> x(dim);
        for (int j = 0; j < dim; ++j)
          x[j] = p % 2 ? (u(rng) < 0.5 ? lo[j] : hi[j]) : lo[j] + (hi[j] - lo[j]) * u(rng);
        for (int j = 0; j < n; ++j) {
          std::vector<double> xp = x, xm = x;
          xp[1 + n + j] = scale[j], xm[1 + n + j] = -scale[j];
          const VecN np = ev.evaluate(xp.data(), k, true).n;
          const VecN nm = ev.evaluate(xm.data(), k, true).n;
          for (int i = 0; i < n; ++i) {
            const double a = 0.5 * (np[i] - nm[i]);
            Interval mv = Ac(i, j);
            for (int l = 0; l < dim; ++l) mv += Ab(i, j).g[l] * (Interval(x[l]) - Interval(c[l]));
            ASSERT_TRUE(inside_slack(Ab(i, j).v, a)) << f.path() << " A value " << i << j;
            ASSERT_TRUE(inside_slack(mv, a)) << f.path() << " A mean value " << i << j;
          }
        }
        ev.set_plant(x.data() + 1 + 3 * n, x[dim - 1]);
        Model m = ev.plant();
        m.gravity.setZero();
        Data d(n);
        VecN q = pr.trajectory->at(x[0]).q, z(n), w(n);
        for (int i = 0; i < n; ++i) q[i] += x[1 + i], z[i] = nd(rng);
        z *= radius * (p % 3 ? 1.0 : u(rng)) / z.norm();
        for (int i = 0; i < n; ++i) w[i] = scale[i] * z[i];
        const VecN g2 = mass_matrix(m, d, q).llt().solve(bias_torque(m, d, q, w));
        for (int i = 0; i < n; ++i) ASSERT_TRUE(inside_slack(ball[i], g2[i])) << f.path() << " D^-1 Gamma " << i;
        // The box |z_j| <= 1 (e' = S z): -u^T D^-1 Gamma[S z, S z] <= quadratic_pattern_upper for every
        // sign pattern u, at corners (every other point) and inside.
        VecN zb(n), wb(n);
        for (int i = 0; i < n; ++i) zb[i] = p % 2 ? (u(rng) < 0.5 ? -1.0 : 1.0) : 2 * u(rng) - 1, wb[i] = scale[i] * zb[i];
        const VecN g3 = mass_matrix(m, d, q).llt().solve(bias_torque(m, d, q, wb));
        for (int pat = 0; pat < (1 << n); ++pat) {
          double val = 0;
          for (int i = 0; i < n; ++i) val -= ((pat >> i) & 1 ? 1.0 : -1.0) * g3[i];
          ASSERT_LE(val, pattern_upper[pat] + 1e-11 * (1 + std::fabs(val))) << f.path() << " pattern " << pat;
        }
      }
    }
  }
  EXPECT_GE(robots, 4);
}
}  // namespace

namespace {
// A random symmetric positive definite n x n matrix D (Q Q^T + n I) D with the diagonal scaling
// D from sqrt(3) to sqrt(1e-4) (like puma560's shoulder against its wrist); D in `d`.
cdcsynth::MatN badly_scaled(std::mt19937& rng, int n, cdcsynth::VecN& d) {
  std::normal_distribution<double> nd;
  cdcsynth::MatN Q(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Q(i, j) = nd(rng);
  d.resize(n);
  for (int i = 0; i < n; ++i) d[i] = std::sqrt(3.0 * std::pow(1e-4 / 3.0, i / 5.0));
  return d.asDiagonal() * (Q * Q.transpose() + n * cdcsynth::MatN::Identity(n, n)) * d.asDiagonal();
}

// The preconditioned solve on a badly scaled interval matrix (diagonal from 1e-4 to 3, like
// puma560's wrist against its shoulder), each entry +-0.8 % wide: ||I - C[A]||_inf and _2 are
// >= 1 there, so only the weighted norm ||T x||_2 proves every member nonsingular; then the
// enclosure of A^-1 b must contain the solution for symmetric members sampled from [A].
TEST(Certify, WeightedPreconditionerEnclosesSolutionsOfABadlyScaledMatrix) {
  using namespace cdcsynth;
  std::mt19937 rng(29);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(-1, 1);
  int weighted = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 6;
    VecN d;
    const MatN A0 = badly_scaled(rng, n, d);
    MatNT<Interval> A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double w = 0.008 * std::sqrt(A0(i, i) * A0(j, j));
        A(i, j) = Interval(A0(i, j) - w, A0(i, j) + w);
      }
    Preconditioner pre;
    if (!pre.init(A)) continue;
    weighted += pre.weighted;
    VecNT<Interval> b(n), x(n);
    VecN bv(n);
    for (int i = 0; i < n; ++i) bv[i] = nd(rng), b[i] = Interval(bv[i]);
    pre.solve(b, x);
    for (int s = 0; s < 200; ++s) {
      MatN As = A0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
          const double w = 0.008 * std::sqrt(A0(i, i) * A0(j, j)) * u(rng);
          As(i, j) += w;
          if (j != i) As(j, i) += w;
        }
      const VecN xs = As.lu().solve(bv);
      for (int i = 0; i < n; ++i)
        ASSERT_TRUE(x[i].lo - 1e-9 * std::fabs(xs[i]) <= xs[i] && xs[i] <= x[i].hi + 1e-9 * std::fabs(xs[i]))
            << trial << " " << i << ": " << xs[i] << " not in [" << x[i].lo << ", " << x[i].hi << "]";
    }
  }
  EXPECT_GE(weighted, 10);  // the weighted norm was what proved it, in most trials
}

// solve_columns, the solve of m right-hand sides at once that every first-order box uses for its
// gradient columns: on well and badly scaled interval matrices with interval right-hand sides,
// each column must contain the solution for sampled members of [A] and of the column, and stay
// near the one-column solve's width (the two start and refine differently).
TEST(Certify, PreconditionedColumnsEncloseEverySampledSolution) {
  using namespace cdcsynth;
  std::mt19937 rng(37);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(-1, 1);
  int solved = 0;
  double worst_ratio = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = trial % 2 ? 6 : 3, m = 1 + trial % 13;
    VecN d;
    const MatN A0 = trial % 4 < 2 ? badly_scaled(rng, n, d) : badly_scaled(rng, n, d) + MatN::Identity(n, n);
    MatNT<Interval> A(n, n);
    const double rel = 0.004;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double w = rel * std::sqrt(std::fabs(A0(i, i) * A0(j, j)));
        A(i, j) = Interval(A0(i, j) - w, A0(i, j) + w);
      }
    Preconditioner pre;
    if (!pre.init(A)) continue;
    ++solved;
    Eigen::MatrixXd bmid(n, m), brad(n, m);  // m may exceed MatN's kMaxDof columns
    std::vector<double> blo(n * m), bhi(n * m), xlo(n * m), xhi(n * m);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < m; ++k) {
        bmid(i, k) = nd(rng), brad(i, k) = 0.01 * std::fabs(nd(rng));
        blo[i * m + k] = bmid(i, k) - brad(i, k), bhi[i * m + k] = bmid(i, k) + brad(i, k);
      }
    pre.solve_columns(m, blo.data(), bhi.data(), xlo.data(), xhi.data());
    for (int k = 0; k < m; ++k) {
      VecNT<Interval> b(n), x(n);
      for (int i = 0; i < n; ++i) b[i] = Interval(blo[i * m + k], bhi[i * m + k]);
      pre.solve(b, x);
      for (int i = 0; i < n; ++i)
        worst_ratio = std::max(worst_ratio, (xhi[i * m + k] - xlo[i * m + k]) / (x[i].hi - x[i].lo));
    }
    for (int s = 0; s < 100; ++s) {
      MatN As = A0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
          const double w = rel * std::sqrt(std::fabs(A0(i, i) * A0(j, j))) * u(rng);
          As(i, j) += w;
          if (j != i) As(j, i) += w;
        }
      const Eigen::PartialPivLU<MatN> lu(As);
      for (int k = 0; k < m; ++k) {
        VecN bs(n);
        for (int i = 0; i < n; ++i) bs[i] = bmid(i, k) + brad(i, k) * u(rng);
        const VecN xs = lu.solve(bs);
        for (int i = 0; i < n; ++i) {
          const double lo = xlo[i * m + k], hi = xhi[i * m + k], tol = 1e-9 * std::fabs(xs[i]);
          ASSERT_TRUE(lo - tol <= xs[i] && xs[i] <= hi + tol)
              << trial << " " << i << " " << k << ": " << xs[i] << " not in [" << lo << ", " << hi << "]";
        }
      }
    }
  }
  EXPECT_GE(solved, 30);
  EXPECT_LT(worst_ratio, 1.05);  // 1.0012 at seed 37 (the printout)
  std::printf("solve_columns: %d systems, widest column %.4f x the one-column solve's\n", solved, worst_ratio);
}

// The same scaling, now as a box's mean-value data: A(z) = A0 + sum_k z_k G_k, |z_k| <= r_k, each
// G_k a relative change D S_k D of A0 (S_k symmetric, ||S_k||_F = 1), as init() gets them from a
// first-order box. The entrywise enclosure's T E T^-1 multiplies E's widths by |T| and |T^-1|;
// the bound built on the centre keeps each coordinate's direction. It must prove every member
// nonsingular where the entrywise one does not, and its solve must contain the sampled
// solutions and stay within a few times their componentwise range (the wrist-like rows too).
TEST(Certify, CentredWeightedPreconditionerKeepsEachCoordinatesDirection) {
  using namespace cdcsynth;
  std::mt19937 rng(31);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 6, m = 10;
  int proven = 0, entrywise_proven = 0;
  double worst_ratio = 0;
  for (int trial = 0; trial < 20; ++trial) {
    VecN d;
    const MatN A0 = badly_scaled(rng, n, d);
    std::vector<MatN> G(m);
    std::vector<double> r(m, 0.5);
    for (int k = 0; k < m; ++k) {
      MatN S(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) S(i, j) = S(j, i) = nd(rng);
      G[k] = d.asDiagonal() * (S / S.norm()) * d.asDiagonal();
    }
    MatNT<Interval> A(n, n), Ac(n, n);
    std::vector<MatNT<Interval>> grads(m, MatNT<Interval>(n, n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Interval acc(A0(i, j));
        for (int k = 0; k < m; ++k) acc += Interval(G[k](i, j)) * Interval(-r[k], r[k]), grads[k](i, j) = Interval(G[k](i, j));
        A(i, j) = acc;
        Ac(i, j) = Interval(A0(i, j));
      }
    Preconditioner plain, pre;
    entrywise_proven += plain.init(A);
    if (!pre.init(A, &Ac, &grads, r.data())) continue;
    ++proven;
    VecNT<Interval> b(n), x(n);
    VecN bv(n);
    for (int i = 0; i < n; ++i) bv[i] = nd(rng), b[i] = Interval(bv[i]);
    pre.solve(b, x);
    VecN lo = VecN::Constant(n, 1e300), hi = VecN::Constant(n, -1e300);
    for (int s = 0; s < 400; ++s) {
      MatN As = A0;
      for (int k = 0; k < m; ++k) As += (s % 2 ? (u(rng) < 0 ? -r[k] : r[k]) : r[k] * u(rng)) * G[k];
      const VecN xs = As.lu().solve(bv);
      lo = lo.cwiseMin(xs), hi = hi.cwiseMax(xs);
      for (int i = 0; i < n; ++i)
        ASSERT_TRUE(x[i].lo - 1e-9 * std::fabs(xs[i]) <= xs[i] && xs[i] <= x[i].hi + 1e-9 * std::fabs(xs[i]))
            << trial << " " << i << ": " << xs[i] << " not in [" << x[i].lo << ", " << x[i].hi << "]";
    }
    for (int i = 0; i < n; ++i) worst_ratio = std::max(worst_ratio, (x[i].hi - x[i].lo) / (hi[i] - lo[i]));
  }
  EXPECT_EQ(proven, 20);
  EXPECT_LE(entrywise_proven, 5);
  EXPECT_LE(worst_ratio, 15.0);  // measured 9.97 (400 samples per trial understate the range a little)
}
}  // namespace
