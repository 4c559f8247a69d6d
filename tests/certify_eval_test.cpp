// Soundness of the interval engine on every shipped robot: on random boxes the interval
// RNEA, mass matrix, D^-1, and the enclosures of n (34) and dD (35) contain 1000 point
// evaluations of the double code inside each box; the first-order (mean-value) form does too.
// The double code's own rounding error (about 1e-15 relative) is allowed as kSlack; every
// box is at least 1e-3 wide, so a wrong enclosure shows up far above it.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <filesystem>
#include <fstream>
#include <random>

#include "../src/analysis/certify_eval.hpp"
#include "../src/analysis/certify_norm.hpp"
#include "../src/analysis/disturbance_evaluator.hpp"
#include "cdcsynth/control/trajectory.hpp"
#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

constexpr double kSlack = 1e-11;

bool inside(const Interval& I, double v) {
  const double s = kSlack * (1 + std::fabs(v));
  return I.lo - s <= v && v <= I.hi + s;
}

// Every shipped robot, the Panda with its armature and its 10 % armature uncertainty among them.
std::vector<std::string> shipped_specs() {
  std::vector<std::string> out;
  for (const auto& f : std::filesystem::directory_iterator(test::source_path("specs")))
    if (f.path().extension() == ".yaml") out.push_back(f.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// ... and paper3dof with a drive train of armature, viscous and Coulomb friction, all uncertain
// (n is enclosed with Coulomb friction too; the N bounds hold it at q'_d, tested below).
std::vector<std::string> specs_with_drive_trains() {
  std::vector<std::string> out = shipped_specs();
  out.push_back(test::paper3dof_with_drive_train("certify_eval_viscous",
                                                "armature: [0.02, 0.01, 0.005], viscous: [0.8, 0.5, 0.3], coulomb: [0.3, 0.2, 0.1]",
                                                "armature: 0.1\n  viscous: 0.2\n  coulomb: 0.1"));
  return out;
}

TEST(IntervalDynamics, RneaMassMatrixAndInverseEncloseEveryPointOnShippedRobots) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const auto specs = specs_with_drive_trains();
  ASSERT_GE(specs.size(), 5u);
  for (const std::string& path : specs) {
    const Spec spec = load_spec(path);
    const int n = spec.dof();
    const Model model = build_model(spec.robot);
    const ModelTpl<Interval> im = model.cast<Interval>();
    Data data(n);
    DataTpl<Interval> idata(n);
    for (int box = 0; box < 4; ++box) {
      const VecN q0 = test::random_vec(rng, n, 1.5), v0 = test::random_vec(rng, n, 1.0),
                 a0 = test::random_vec(rng, n, 2.0);
      const double wq = 0.02, wv = 0.05, wa = 0.1;
      VecNT<Interval> Q(n), V(n), A(n);
      for (int i = 0; i < n; ++i) {
        Q[i] = Interval(q0[i] - wq, q0[i] + wq);
        V[i] = Interval(v0[i] - wv, v0[i] + wv);
        A[i] = Interval(a0[i] - wa, a0[i] + wa);
      }
      const VecNT<Interval> tau = rnea(im, idata, Q, V, A);
      const MatNT<Interval> D = mass_matrix(im, idata, Q);
      MatNT<Interval> L(n, n), Dinv(n, n);
      ASSERT_TRUE(interval_cholesky(D, L)) << path;
      for (int j = 0; j < n; ++j) {
        VecNT<Interval> col = VecNT<Interval>::Zero(n);
        for (int i = 0; i < n; ++i) col[i] = Interval(i == j ? 1.0 : 0.0);
        interval_cholesky_solve(L, col);
        Dinv.col(j) = col;
      }
      for (int p = 0; p < 1000; ++p) {
        VecN q(n), v(n), a(n);
        for (int i = 0; i < n; ++i) {
          // corners of the box half of the time, where enclosures are tightest
          q[i] = q0[i] + wq * (p % 2 ? (u(rng) < 0.5 ? -1 : 1) : 2 * u(rng) - 1);
          v[i] = v0[i] + wv * (2 * u(rng) - 1);
          a[i] = a0[i] + wa * (2 * u(rng) - 1);
        }
        const VecN t = rnea(model, data, q, v, a);
        const MatN Dp = mass_matrix(model, data, q);
        const MatN Di = Dp.llt().solve(MatN::Identity(n, n));
        for (int i = 0; i < n; ++i) {
          ASSERT_TRUE(inside(tau[i], t[i])) << path << " tau " << i << ": " << t[i] << " not in ["
                                            << tau[i].lo << ", " << tau[i].hi << "]";
          for (int j = 0; j < n; ++j) {
            ASSERT_TRUE(inside(D(i, j), Dp(i, j))) << path << " D";
            ASSERT_TRUE(inside(Dinv(i, j), Di(i, j))) << path << " D^-1";
          }
        }
      }
    }
  }
}

// D is affine in a payload's mass m, so dD/dm depends on q only. On a box of q and m the
// first-order form's enclosure of dD/dm must stay close to that derivative's range over the
// box's q (sampled): an evaluation that subtracts two enclosures of one payload-dependent
// quantity (the parallel-axis shift's -2 p_i u_i + 2 p.u on the diagonal, u = R h + m p / 2)
// widens it by 4 |p_i| times u_i's width instead, on puma560's wrist several hundred times the
// true variation (the payload sits on joint 4's axis there).
TEST(IntervalDynamics, PayloadGradientOfTheMassMatrixStaysNearItsRange) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  using F = FirstOrder<16>;
  for (const std::string& path : shipped_specs()) {
    const Spec spec = load_spec(path);
    const int n = spec.dof();
    const Model model = build_model(spec.robot);
    Data data(n);
    DataTpl<F> fdata(n);
    const double m1 = 2.5, w = 0.01;
    double worst = 0;
    for (int trial = 0; trial < 4; ++trial) {
      const VecN q0 = test::random_vec(rng, n, 1.5);
      // a point mass at a random point of the last body (trial 0: its origin)
      const Vec3 c = trial == 0 ? Vec3(0, 0, 0) : Vec3(test::random_vec(rng, 3, 0.1));
      auto with_payload = [&](auto& mdl, const auto& m) {
        using T = std::decay_t<decltype(m)>;
        const int b = n - 1;
        mdl.mass[b] = mdl.mass[b] + m;
        for (int a = 0; a < 3; ++a) mdl.first_moment[b][a] = mdl.first_moment[b][a] + m * T(c[a]);
        for (int a = 0; a < 3; ++a)
          for (int d = 0; d < 3; ++d)
            mdl.inertia_origin[b](a, d) = mdl.inertia_origin[b](a, d) + m * T((a == d ? c.squaredNorm() : 0.0) - c[a] * c[d]);
      };
      ModelTpl<F> fm = model.cast<F>();
      with_payload(fm, F::variable(Interval(0.0, m1), 0));
      VecNT<F> Q(n);
      for (int i = 0; i < n; ++i) Q[i] = F::variable(Interval(q0[i] - w, q0[i] + w), 1 + i);
      const MatNT<F> D = mass_matrix(fm, fdata, Q);
      Model mh = model;
      with_payload(mh, 1.0);
      MatN lo = MatN::Constant(n, n, 1e300), hi = MatN::Constant(n, n, -1e300);
      for (int p = 0; p < 200; ++p) {
        VecN q(n);
        for (int i = 0; i < n; ++i) q[i] = q0[i] + w * (p % 2 ? (u(rng) < 0 ? -1 : 1) : u(rng));
        const MatN Dm = mass_matrix(mh, data, q);  // (a reference to data.D: copied)
        const MatN d = Dm - mass_matrix(model, data, q);  // dD/dm at q
        lo = lo.cwiseMin(d), hi = hi.cwiseMax(d);
      }
      const double scale = std::max(hi.cwiseAbs().maxCoeff(), lo.cwiseAbs().maxCoeff());
      const MatN Dq = mass_matrix(mh, data, q0);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const Interval& g = D(i, j).g[0];
          EXPECT_TRUE(g.lo <= lo(i, j) + 1e-9 * scale && hi(i, j) <= g.hi + 1e-9 * scale) << path << " D(" << i << ", " << j << "): [" << g.lo << ", " << g.hi << "] vs [" << lo(i, j) << ", " << hi(i, j) << "]";
          // over the payload's range, relative to D's Jacobi scaling (what a preconditioned solve sees)
          const double excess = m1 * ((g.hi - g.lo) - (hi(i, j) - lo(i, j)));
          worst = std::max(worst, excess / std::sqrt(Dq(i, i) * Dq(j, j)));
        }
    }
    // Measured: at most 0.12 (paper3dof-rods-urdf), puma560 0.095; with the diagonal's
    // cancellation puma560 had 1.12 and paper3dof 0.107 against 0.020.
    EXPECT_LE(worst, 0.25) << path << ": the enclosure of dD/dm exceeds its range by " << worst
                           << " of D's scale over the payload range";
  }
}

// The disturbance on a box of the full layout [t, e, e', s, relative errors, payload].
TEST(IntervalDynamics, DisturbanceEnclosuresContainTheEvaluatorOnShippedRobots) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  int naturals = 0;
  bool panda = false, viscous = false, coulomb = false;
  for (const std::string& path : specs_with_drive_trains()) {
    const Spec spec = load_spec(path);
    for (const UncertainParameter& u : spec.uncertainty.parameters) {
      panda = panda || (u.kind == ParameterKind::Armature && spec.dof() == 7);
      viscous = viscous || u.kind == ParameterKind::Viscous;
      coulomb = coulomb || u.kind == ParameterKind::Coulomb;
    }
    const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
    const int n = pr.n, dim = pr.dimension();
    ASSERT_LE(dim, 56);
    DisturbanceEvaluator ev(pr);
    DisturbanceEnclosure<Interval> iv(pr);
    DisturbanceEnclosure<FirstOrder<56>> fo(pr);
    DisturbanceEnclosure<Interval> centre(pr);
    for (int box = 0; box < 3; ++box) {
      const int k = static_cast<int>(u(rng) * (pr.samples() - 1));
      std::vector<double> lo(dim), hi(dim);
      lo[0] = k * pr.tbeta, hi[0] = std::min((k + 1) * pr.tbeta, pr.duration);
      for (int i = 0; i < 3 * n; ++i) {
        const double c = 0.02 * (2 * u(rng) - 1), w = i < n ? 0.005 : 0.05;
        lo[1 + i] = c - w, hi[1 + i] = c + w;
      }
      // A fifth of each parameter's range and a tenth of the payload range: on the whole
      // payload range the natural extension of D is too wide to prove it positive definite
      // (the branch and bound splits such boxes).
      for (int j = 0; j < pr.p; ++j) {
        const double b = pr.uncertainty.parameters[j].bound, a = -b + 1.8 * b * u(rng);
        lo[1 + 3 * n + j] = a, hi[1 + 3 * n + j] = a + 0.2 * b;
      }
      const double p0 = pr.uncertainty.payload_min, pw = pr.uncertainty.payload_max - p0;
      lo[dim - 1] = p0 + 0.98 * pw * u(rng), hi[dim - 1] = lo[dim - 1] + 0.02 * pw;
      std::vector<Interval> X(dim);
      std::vector<FirstOrder<56>> F(dim);
      std::vector<Interval> C(dim);
      std::vector<double> c(dim), radius(dim);
      for (int j = 0; j < dim; ++j) {
        X[j] = Interval(lo[j], hi[j]);
        F[j] = FirstOrder<56>::variable(X[j], j);
        c[j] = 0.5 * (lo[j] + hi[j]);
        C[j] = Interval(c[j]);
        radius[j] = std::max(hi[j] - c[j], c[j] - lo[j]) * (1 + 1e-15);
      }
      // The plain natural extension may fail to prove D positive definite on puma560's
      // boxes (wrapping over 6 rotations); it is checked where it succeeds.
      const bool natural = iv.evaluate(X.data(), k, true);
      naturals += natural;
      ASSERT_TRUE(centre.evaluate(C.data(), k, true)) << path;
      // as the branch and bound evaluates a box: D and h narrowed by their mean-value forms
      ASSERT_TRUE(fo.evaluate(F.data(), k, true, &centre, radius.data(), dim)) << path;
      // The quadratic part of n in e' (the N bounds' remainder): D^-1 Gamma(q)[w, w] for w in W.
      VecNT<Interval> W(n), quad(n);
      for (int i = 0; i < n; ++i) W[i] = Interval(-0.3, 0.3);
      ASSERT_TRUE(fo.quadratic_velocity(W, quad)) << path;
      for (int p = 0; p < 1000; ++p) {
        std::vector<double> x(dim);
        for (int j = 0; j < dim; ++j)
          x[j] = p % 2 ? (u(rng) < 0.5 ? lo[j] : hi[j]) : lo[j] + (hi[j] - lo[j]) * u(rng);
        {
          ev.set_plant(x.data() + 1 + 3 * n, x[dim - 1]);
          Model m = ev.plant();  // D with the armature; Gamma[w, w] without gravity and friction
          m.gravity.setZero();
          Data d(n);
          VecN q = pr.trajectory->at(x[0]).q, w(n);
          for (int i = 0; i < n; ++i) q[i] += x[1 + i], w[i] = 0.3 * (2 * u(rng) - 1);
          const MatN Dq = mass_matrix(m, d, q);
          m.viscous.fill(0.0), m.coulomb.fill(0.0);
          const VecN g2 = Dq.llt().solve(bias_torque(m, d, q, w));
          for (int i = 0; i < n; ++i) ASSERT_TRUE(inside(quad[i], g2[i])) << path << " D^-1 Gamma[w, w] " << i;
        }
        const DisturbanceValue& v = ev.evaluate(x.data(), k, true);
        for (int i = 0; i < n; ++i) {
          // mean-value form: f(x) in f(c) + sum_j G_j (x_j - c_j)
          Interval mv = centre.n[i];
          for (int j = 0; j < dim; ++j) mv += fo.n[i].g[j] * (Interval(x[j]) - Interval(c[j]));
          ASSERT_TRUE(!natural || inside(iv.n[i], v.n[i])) << path << " n " << i;
          ASSERT_TRUE(inside(fo.n[i].v, v.n[i])) << path << " n (first order) " << i;
          ASSERT_TRUE(inside(mv, v.n[i])) << path << " n (mean value) " << i;
          for (int j = 0; j < n; ++j) {
            Interval md = centre.dD(i, j);
            for (int l = 0; l < dim; ++l) md += fo.dD(i, j).g[l] * (Interval(x[l]) - Interval(c[l]));
            ASSERT_TRUE(!natural || inside(iv.dD(i, j), v.dD(i, j))) << path << " dD " << i << j;
            ASSERT_TRUE(inside(fo.dD(i, j).v, v.dD(i, j))) << path << " dD (first order) " << i << j;
            ASSERT_TRUE(inside(md, v.dD(i, j))) << path << " dD (mean value) " << i << j;
          }
        }
      }
    }
  }
  EXPECT_GE(naturals, 9);  // the natural extension was checked on most boxes
  EXPECT_TRUE(panda && viscous && coulomb);  // the drive-train cases were among them
}

// The second-order form (certify.cpp, second_order_gradients) on the box coordinates t, e,
// relative errors and payload (e', s at points): on random boxes of paper3dof and planar2 the
// Hessian enclosure of n contains central second differences of the double evaluator at 100
// points per box, in coordinates scaled to the box ([-1, 1] each: H_z = w_a w_b H_x); the
// differences' own error (step 1e-3 of the box) is far below the 1e-5 allowed.
TEST(IntervalDynamics, SecondOrderHessianOfTheDisturbanceEnclosesSecondDifferences) {
  using SO = SecondOrder<13>;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0, 1);
  int checked = 0;
  for (const char* name : {"specs/paper3dof.yaml", "specs/planar2.yaml"}) {
    const Spec spec = load_spec(test::source_path(name));
    const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
    const int n = pr.n, dim = pr.dimension();
    std::vector<int> vars{0};
    for (int i = 0; i < n; ++i) vars.push_back(1 + i);
    for (int j = 0; j < pr.p; ++j) vars.push_back(1 + 3 * n + j);
    vars.push_back(dim - 1);
    ASSERT_LE(static_cast<int>(vars.size()), 13) << name;
    DisturbanceEvaluator ev(pr);
    DisturbanceEnclosure<SO> so(pr);
    DisturbanceEnclosure<Interval> centre(pr);
    for (int box = 0; box < 4; ++box) {
      const int k = static_cast<int>(u(rng) * (pr.samples() - 1));
      std::vector<double> lo(dim), hi(dim);
      lo[0] = k * pr.tbeta, hi[0] = std::min((k + 1) * pr.tbeta, pr.duration);
      for (int i = 0; i < 3 * n; ++i) {
        const double c = 0.02 * (2 * u(rng) - 1), w = i < n ? 0.01 : 0.0;  // e' and s: points
        lo[1 + i] = c - w, hi[1 + i] = c + w;
      }
      for (int j = 0; j < pr.p; ++j) {
        const double b = pr.uncertainty.parameters[j].bound, a = -b + 1.6 * b * u(rng);
        lo[1 + 3 * n + j] = a, hi[1 + 3 * n + j] = a + 0.4 * b;
      }
      const double p0 = pr.uncertainty.payload_min, pw = pr.uncertainty.payload_max - p0;
      lo[dim - 1] = p0 + 0.9 * pw * u(rng), hi[dim - 1] = lo[dim - 1] + 0.1 * pw;
      std::vector<SO> X(dim);
      std::vector<Interval> C(dim);
      std::vector<double> c(dim), w(dim), radius(vars.size());
      for (int j = 0; j < dim; ++j) {
        c[j] = 0.5 * (lo[j] + hi[j]), w[j] = 0.5 * (hi[j] - lo[j]);
        X[j] = SO(Interval(lo[j], hi[j]));
        C[j] = Interval(c[j]);
      }
      for (size_t a = 0; a < vars.size(); ++a) {
        X[vars[a]] = SO::variable(Interval(lo[vars[a]], hi[vars[a]]), static_cast<int>(a));
        radius[a] = w[vars[a]] * (1 + 1e-15);
      }
      ASSERT_TRUE(centre.evaluate(C.data(), k, true)) << name;
      ASSERT_TRUE(so.evaluate(X.data(), k, true, &centre, radius.data(), static_cast<int>(vars.size()))) << name;
      const double h = 1e-3;
      for (int p = 0; p < 100; ++p) {
        std::vector<double> z(dim, 0.0);
        for (int j : vars) z[j] = (2 * u(rng) - 1) * (1 - 2 * h);
        auto at = [&](int a, double da, int b, double db) {
          std::vector<double> x(dim);
          for (int j = 0; j < dim; ++j) x[j] = c[j] + w[j] * z[j];
          x[vars[a]] += w[vars[a]] * da;
          x[vars[b]] += w[vars[b]] * db;
          return VecN(ev.evaluate(x.data(), k, true).n);
        };
        const VecN f0 = at(0, 0, 0, 0);
        for (size_t a = 0; a < vars.size(); ++a)
          for (size_t b = a; b < vars.size(); ++b) {
            VecN d2;
            if (a == b) d2 = (at(a, h, a, 0) - 2 * f0 + at(a, -h, a, 0)) / (h * h);
            else d2 = (at(a, h, b, h) - at(a, h, b, -h) - at(a, -h, b, h) + at(a, -h, b, -h)) / (4 * h * h);
            const Interval scale = Interval(w[vars[a]]) * Interval(w[vars[b]]);
            for (int i = 0; i < n; ++i) {
              const Interval hz = so.n[i].h[SO::pair(static_cast<int>(a), static_cast<int>(b))] * scale;
              const double slack = 1e-5 * (1 + std::fabs(d2[i]));
              ASSERT_TRUE(hz.lo - slack <= d2[i] && d2[i] <= hz.hi + slack)
                  << name << " n_" << i << " pair " << a << "," << b << ": " << d2[i] << " not in [" << hz.lo << ", " << hz.hi << "]";
              ++checked;
            }
          }
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

// Coulomb friction in the N bounds (DisturbanceEnclosure::coulomb_split): with its velocity held
// at q'_d, the enclosure of n over a box that includes e' ranges, minus coulomb_remainder, holds
// the true n (which without the remainder it does not, where q'_d is near 0: checked below); and
// the held n is exactly affine plus quadratic in e' with edot_coefficient's A(y) and the
// quadratic D^-1 Gamma(q)[e', e'] (which fails if edot_coefficient keeps the Coulomb term).
TEST(IntervalDynamics, CoulombFrictionHeldAtTheDesiredVelocityPlusItsRemainderEnclosesN) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  const Spec spec = load_spec(test::paper3dof_with_drive_train(
      "certify_eval_coulomb", "armature: [0.02, 0.01, 0.005], viscous: [0.8, 0.5, 0.3], coulomb: [0.3, 0.2, 0.1]",
      "armature: 0.1\n  viscous: 0.2\n  coulomb: 0.1"));
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  const int n = pr.n, dim = pr.dimension();
  ASSERT_TRUE(pr.model.drive_train);
  DisturbanceEvaluator ev(pr);
  DisturbanceEnclosure<FirstOrder<56>> fo(pr);
  DisturbanceEnclosure<Interval> centre(pr), at0(pr), at(pr);
  fo.coulomb_split = centre.coulomb_split = at0.coulomb_split = at.coulomb_split = true;
  int outside_without = 0, boxes = 0, structure = 0;
  for (int k = 0; k < pr.samples() && boxes < 6; ++k) {
    // cells where a joint's desired velocity is near 0, where the Coulomb term switches
    const VecN qd = pr.trajectory->at(pr.sample_time(k)).qd;
    if (qd.cwiseAbs().minCoeff() > 0.1) continue;
    ++boxes;
    std::vector<double> lo(dim), hi(dim);
    lo[0] = k * pr.tbeta, hi[0] = std::min((k + 1) * pr.tbeta, pr.duration);
    const double we = 0.25;  // e' in [-we, we]
    for (int i = 0; i < n; ++i) {
      const double c = 0.01 * (2 * u(rng) - 1);
      lo[1 + i] = c - 0.005, hi[1 + i] = c + 0.005;        // e
      lo[1 + n + i] = -we, hi[1 + n + i] = we;              // e'
      lo[1 + 2 * n + i] = c - 0.01, hi[1 + 2 * n + i] = c + 0.01;  // s
    }
    for (int j = 0; j < pr.p; ++j) {
      const double b = pr.uncertainty.parameters[j].bound, a = -b + 1.8 * b * u(rng);
      lo[1 + 3 * n + j] = a, hi[1 + 3 * n + j] = a + 0.2 * b;
    }
    lo[dim - 1] = hi[dim - 1] = pr.uncertainty.payload_min;
    std::vector<FirstOrder<56>> F(dim);
    std::vector<Interval> C(dim);
    std::vector<double> c(dim), radius(dim);
    for (int j = 0; j < dim; ++j) {
      F[j] = FirstOrder<56>::variable(Interval(lo[j], hi[j]), j);
      c[j] = 0.5 * (lo[j] + hi[j]);
      C[j] = Interval(c[j]);
      radius[j] = std::max(hi[j] - c[j], c[j] - lo[j]) * (1 + 1e-15);
    }
    ASSERT_TRUE(centre.evaluate(C.data(), k, true));
    ASSERT_TRUE(fo.evaluate(F.data(), k, true, &centre, radius.data(), dim));
    VecNT<Interval> cq(n), shift(n);
    MatNT<Interval> cols;
    ASSERT_TRUE(fo.coulomb_remainder(VecN::Constant(n, we), cq));
    ASSERT_TRUE(fo.coulomb_columns(VecN::Constant(n, we), shift, cols));  // the bounds' form of it
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) shift[i] += cols(i, j) * Interval(-1.0, 1.0);
    for (int p = 0; p < 1000; ++p) {
      std::vector<double> x(dim);
      for (int j = 0; j < dim; ++j) x[j] = p % 2 ? (u(rng) < 0.5 ? lo[j] : hi[j]) : lo[j] + (hi[j] - lo[j]) * u(rng);
      const VecN nv = ev.evaluate(x.data(), k, true).n;
      for (int i = 0; i < n; ++i) {
        ASSERT_TRUE(inside(fo.n[i].v - cq[i], nv[i])) << "n_" << i << " = " << nv[i] << " not in the held n minus the remainder";
        ASSERT_TRUE(inside(fo.n[i].v - shift[i], nv[i])) << "n_" << i << " = " << nv[i] << " not in the held n minus the columns";
        outside_without += !inside(fo.n[i].v, nv[i]);
      }
      if (p % 10) continue;
      // The structure at a point: n_held(y, e') = n_held(y, 0) + A(y) e' - D^-1 Gamma(q)[e', e'].
      std::vector<double> x0 = x;
      for (int i = 0; i < n; ++i) x0[1 + n + i] = 0.0, x0[1 + 2 * n + i] = x[1 + 2 * n + i] = 0.0;
      std::vector<Interval> X(x.begin(), x.end()), X0(x0.begin(), x0.end());
      ASSERT_TRUE(at.evaluate(X.data(), k, true));
      ASSERT_TRUE(at0.evaluate(X0.data(), k, true));
      MatNT<Interval> A;
      at0.edot_coefficient(VecN::Ones(n), A);
      ev.set_plant(x.data() + 1 + 3 * n, x[dim - 1]);
      Model m = ev.plant();
      m.gravity.setZero();
      Data d(n);
      VecN q = pr.trajectory->at(x[0]).q, w(n);
      for (int i = 0; i < n; ++i) q[i] += x[1 + i], w[i] = x[1 + n + i];
      const MatN Dq = mass_matrix(m, d, q);
      m.viscous.fill(0.0), m.coulomb.fill(0.0);
      const VecN quad = Dq.llt().solve(bias_torque(m, d, q, w));
      for (int i = 0; i < n; ++i) {
        Interval rest = at.n[i] - at0.n[i] + Interval(quad[i]);
        for (int j = 0; j < n; ++j) rest -= A(i, j) * Interval(w[j]);
        const double slack = 1e-9 * (1 + at.n[i].mag());
        ASSERT_TRUE(rest.lo - slack <= 0 && 0 <= rest.hi + slack)
            << "n_" << i << ": the held n is not affine plus quadratic in e' (off by [" << rest.lo << ", " << rest.hi << "])";
        ++structure;
      }
    }
    k += 7;  // spread the boxes over the trajectory
  }
  EXPECT_GE(boxes, 3);
  EXPECT_GT(structure, 500);
  EXPECT_GT(outside_without, 100);  // the remainder was needed
}

// The dual bound of max ||a + sum_b J_b w_b|| over ||w_b|| <= 1 (the N bound's core): above
// the maximum found by projected gradient ascent from many starts, and close to it (a linear
// map of small blocks is nearly the first-order maximum ||a|| + sum_b ||J_b^T a|| / ||a||).
TEST(IntervalDynamics, BlocksAffineUpperIsAboveAndCloseToTheMaximum) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  int tight = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 6, nb = 1 + trial % 5;
    std::vector<int> starts{0};
    for (int b = 0; b < nb; ++b) starts.push_back(starts.back() + 1 + (trial / 5 + b) % 3);
    const int m = starts.back();
    const double scale = trial % 2 ? 0.05 : 1.0;  // small blocks (nearly linear regime) or not
    VecN a(n);
    for (int i = 0; i < n; ++i) a[i] = g(rng);
    Eigen::MatrixXd J(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) J(i, j) = scale * g(rng);
    Eigen::VectorXd wmax;
    const double ub = blocks_affine_upper(a, J, starts, wmax);
    auto value = [&](const Eigen::VectorXd& w) { return (a + J * w).norm(); };
    auto project = [&](Eigen::VectorXd& w) {
      for (int b = 0; b < nb; ++b) {
        auto s = w.segment(starts[b], starts[b + 1] - starts[b]);
        if (s.norm() > 1) s /= s.norm();
      }
    };
    double best = value(wmax);
    EXPECT_LE(best, ub * (1 + 1e-12)) << trial;  // the returned maximiser is feasible
    for (int start = 0; start < 30; ++start) {
      Eigen::VectorXd w(m);
      for (int j = 0; j < m; ++j) w[j] = 2 * u(rng) - 1;
      project(w);
      for (int it = 0; it < 200; ++it) {  // ascent on ||a + J w||^2, projected on the blocks
        const VecN r = a + J * w;
        w += 0.5 / (1 + J.squaredNorm()) * (J.transpose() * r);
        project(w);
      }
      best = std::max(best, value(w));
    }
    EXPECT_GE(ub, best) << trial;
    if (scale < 1) {
      EXPECT_LE(ub, best * 1.01) << trial;
      tight += ub <= best * 1.001;
    }
  }
  EXPECT_GE(tight, 50);  // in the nearly linear regime the bound is mostly within 0.1 %
}

// The same with a box remainder |rho_i| <= rbox_i as one-column blocks (the N bound near the
// lower bound): above the maximum found by ascent with rho at the box's best vertex for each w,
// and in most cases below the old form, core + ||rbox||_2 (not always: with n more blocks the
// dual form's relaxation can be looser, by up to 0.6 % in 4 of these 120 cases; the N bound
// keeps the smaller of the two).
TEST(IntervalDynamics, BlocksAffineBoxUpperIsAboveTheMaximumAndMostlyBelowCorePlusRemainderNorm) {
  std::mt19937 rng(13);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  int below = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 2 + trial % 5, nb = 1 + trial % 4;
    std::vector<int> starts{0};
    for (int b = 0; b < nb; ++b) starts.push_back(starts.back() + 1 + (trial / 4 + b) % 3);
    const int m = starts.back();
    VecN a(n), rbox(n);
    for (int i = 0; i < n; ++i) a[i] = g(rng), rbox[i] = 0.2 * u(rng) * (trial % 3 ? 1.0 : 0.1);
    Eigen::MatrixXd J(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) J(i, j) = 0.3 * g(rng);
    Eigen::VectorXd wcore, wbox;
    const double core = blocks_affine_upper(a, J, starts, wcore);
    const double boxed = blocks_affine_box_upper(a, J, starts, rbox, wbox);
    ASSERT_EQ(wbox.size(), m);
    // For fixed w the box's best rho is rbox_i sign((a + J w)_i).
    auto value = [&](const Eigen::VectorXd& w) {
      VecN v = a + J * w;
      for (int i = 0; i < n; ++i) v[i] += v[i] >= 0 ? rbox[i] : -rbox[i];
      return v.norm();
    };
    auto project = [&](Eigen::VectorXd& w) {
      for (int b = 0; b < nb; ++b) {
        auto sg = w.segment(starts[b], starts[b + 1] - starts[b]);
        if (sg.norm() > 1) sg /= sg.norm();
      }
    };
    double best = value(wbox);
    for (int start = 0; start < 30; ++start) {
      Eigen::VectorXd w(m);
      for (int j = 0; j < m; ++j) w[j] = 2 * u(rng) - 1;
      project(w);
      for (int it = 0; it < 200; ++it) {
        VecN r = a + J * w;
        for (int i = 0; i < n; ++i) r[i] += r[i] >= 0 ? rbox[i] : -rbox[i];
        w += 0.5 / (1 + J.squaredNorm()) * (J.transpose() * r);
        project(w);
      }
      best = std::max(best, value(w));
    }
    EXPECT_GE(boxed, best) << trial;
    EXPECT_LE(boxed, (core + rbox.norm()) * 1.02) << trial;
    below += boxed < (core + rbox.norm()) * (1 - 1e-3);
  }
  EXPECT_GE(below, 60);
}

// A box over several held-sample cells (certify.cpp's root boxes) evaluates with held_last: the
// held q''bar_d, h^_d and D^_d enter as their hulls over samples k..held_last, so at any point the
// enclosures of n and dD contain the values with each of those samples held. Without the hulls
// (sample k only) they would not: checked too, so the test is not vacuous.
TEST(IntervalDynamics, HeldSampleHullsContainEverySamplesValue) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
  const int n = pr.n, dim = pr.dimension();
  DisturbanceEvaluator ev(pr);
  DisturbanceEnclosure<Interval> hulls(pr), one(pr);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  int outside_one = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int k = static_cast<int>((0.5 + 0.5 * u(rng)) * (pr.samples() - 6)), last = k + 4;
    std::vector<double> x(dim, 0.0);
    x[0] = pr.sample_time(k) + (0.5 + 0.5 * u(rng)) * (pr.sample_time(last + 1) - pr.sample_time(k));
    for (int i = 1; i < 1 + 3 * n; ++i) x[i] = 0.05 * u(rng);
    for (int j = 0; j < pr.p; ++j) x[1 + 3 * n + j] = pr.uncertainty.parameters[j].bound * u(rng);
    x[dim - 1] = pr.uncertainty.payload_min + (0.5 + 0.5 * u(rng)) * (pr.uncertainty.payload_max - pr.uncertainty.payload_min);
    std::vector<Interval> X(dim);
    for (int j = 0; j < dim; ++j) X[j] = Interval(x[j]);
    hulls.held_last = last;
    ASSERT_TRUE(hulls.evaluate(X.data(), k, true));
    ASSERT_TRUE(one.evaluate(X.data(), k, true));
    for (int j = k; j <= last; ++j) {
      const DisturbanceValue& v = ev.evaluate(x.data(), j, true);
      for (int i = 0; i < n; ++i) {
        EXPECT_TRUE(hulls.n[i].contains(v.n[i])) << "sample " << j << " of " << k << ".." << last << ", n_" << i;
        outside_one += !one.n[i].contains(v.n[i]);
        for (int c = 0; c < n; ++c) EXPECT_TRUE(hulls.dD(i, c).contains(v.dD(i, c))) << "sample " << j << ", dD";
      }
    }
  }
  EXPECT_GT(outside_one, 20) << "the samples' values are inside one sample's enclosure: the test proves nothing";
}

// A CSV trajectory's spline (irregular knots, two joints): on random intervals of t, within a
// segment, across one to three knots, thin, and at both ends, the enclosures of q_d, q'_d, q''_d
// contain the double trajectory's values; the first-order gradients contain q'_d, q''_d and every
// difference quotient of q''_d (its third derivative jumps at knots); the second-order form's
// t-Hessian contains q''_d and q''_d's difference quotients for q_d, q'_d, and is 0 for q''_d
// within a segment and the whole line across a knot.
TEST(IntervalDynamics, CsvSplineEnclosuresContainTheTrajectoryAndItsDerivatives) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(0, 1);
  const std::string file = test::temp_dir("spline_enclosure") + "/t.csv";
  {
    std::ofstream out(file);
    out << "t,q1,q2\n";
    double t = 0;
    for (int r = 0; r < 14; ++r) {
      out << t << "," << std::sin(3 * t) + 0.3 * u(rng) << "," << 0.5 * t * t - 0.2 * u(rng) << "\n";
      t += 0.02 + 0.08 * u(rng);
    }
  }
  TrajectorySpec spec;
  spec.type = "csv";
  spec.file = file;
  const std::unique_ptr<Trajectory> tr = make_trajectory(spec, 2);
  const SplineKnots& sp = *tr->spline();
  const double T = tr->duration();
  // q'_d is continuous at the end: at T the last segment's value (trajectory.cpp)
  EXPECT_NEAR(tr->at(T).qd[0], tr->at(T - 1e-9).qd[0], 1e-6);
  using SO = SecondOrder<13>;
  int straddling = 0, interior_extrema = 0;
  for (int trial = 0; trial < 600; ++trial) {
    double a, b;
    const int kind = trial % 5;
    const size_t k = 1 + static_cast<size_t>(u(rng) * (sp.t.size() - 3));
    if (kind == 0) a = sp.t[k] + 0.2 * u(rng) * (sp.t[k + 1] - sp.t[k]), b = a + 0.6 * u(rng) * (sp.t[k + 1] - a);
    else if (kind == 1) a = sp.t[k] - 0.5 * u(rng) * (sp.t[k] - sp.t[k - 1]), b = sp.t[k + 1 + (trial % 2)] - 1e-3 * u(rng);
    else if (kind == 2) a = b = u(rng) * T;
    else if (kind == 3) a = 0, b = (0.05 + 0.3 * u(rng)) * T;
    else b = T, a = (0.6 + 0.3 * u(rng)) * T;
    b = std::min(b, T);
    bool across = false;
    for (double tk : sp.t) across = across || (a < tk && tk < b);
    straddling += across;
    VecNT<Interval> qi, qdi, qddi;
    VecNT<FirstOrder<16>> qf, qdf, qddf;
    VecNT<SO> qs, qds, qdds;
    desired_enclosure(spec, tr.get(), Interval(a, b), qi, qdi, qddi);
    desired_enclosure(spec, tr.get(), FirstOrder<16>::variable(Interval(a, b), 0), qf, qdf, qddf);
    desired_enclosure(spec, tr.get(), SO::variable(Interval(a, b), 0), qs, qds, qdds);
    for (int i = 0; i < 2; ++i) {
      const Interval h_qdd = qdds[i].h[SO::pair(0, 0)], h_qd = qds[i].h[SO::pair(0, 0)], h_q = qs[i].h[SO::pair(0, 0)];
      const Interval gf_q = qf[i].g[0], gs_q = qs[i].g[0], gf_qd = qdf[i].g[0], gs_qd = qds[i].g[0];
      const Interval gf_qdd = qddf[i].g[0], gs_qdd = qdds[i].g[0];
      if (across) {
        const double inf = std::numeric_limits<double>::infinity();  // the whole line, not NaN
        EXPECT_TRUE(h_qdd.lo == -inf && h_qdd.hi == inf) << "[" << a << ", " << b << "]: " << h_qdd.lo << ", " << h_qdd.hi;
      } else if (b > a) {
        EXPECT_TRUE(h_qdd.contains(0.0) && std::isfinite(h_qdd.hi));
      }
      double lo_qd = 1e300, hi_qd = -1e300;
      for (int j = 0; j <= 40; ++j) {
        const double t = a + (b - a) * j / 40.0;
        const TrajectoryPoint p = tr->at(t);
        lo_qd = std::min(lo_qd, p.qd[i]), hi_qd = std::max(hi_qd, p.qd[i]);
        for (const auto* q : {&qi[i], &qf[i].v, &qs[i].v}) EXPECT_TRUE(inside(*q, p.q[i])) << "q at " << t;
        for (const auto* q : {&qdi[i], &qdf[i].v, &qds[i].v}) EXPECT_TRUE(inside(*q, p.qd[i])) << "q' at " << t;
        for (const auto* q : {&qddi[i], &qddf[i].v, &qdds[i].v}) EXPECT_TRUE(inside(*q, p.qdd[i])) << "q'' at " << t;
        EXPECT_TRUE(inside(gf_q, p.qd[i]) && inside(gs_q, p.qd[i])) << "dq/dt at " << t;
        EXPECT_TRUE(inside(gf_qd, p.qdd[i]) && inside(gs_qd, p.qdd[i])) << "dq'/dt at " << t;
        EXPECT_TRUE(inside(h_q, p.qdd[i])) << "d2q/dt2 at " << t;
        if (j > 0) {  // difference quotients of q''_d (third derivative: mean value, Lipschitz)
          const double t0 = a + (b - a) * (j - 1) / 40.0;
          if (t - t0 < 1e-6) continue;
          const double dq3 = (p.qdd[i] - tr->at(t0).qdd[i]) / (t - t0);
          const double tol = 1e-6 * (1 + std::fabs(dq3));
          EXPECT_TRUE(gf_qdd.lo - tol <= dq3 && dq3 <= gf_qdd.hi + tol) << "dq''/dt near " << t;
          EXPECT_TRUE(gs_qdd.lo - tol <= dq3 && dq3 <= gs_qdd.hi + tol) << "dq''/dt near " << t;
          EXPECT_TRUE(h_qd.lo - tol <= dq3 && dq3 <= h_qd.hi + tol) << "d2q'/dt2 near " << t;
        }
      }
      // q'_d with an extremum inside [a, b], away from its ends: its range is not the ends' hull
      const double ends_lo = std::min(tr->at(a).qd[i], tr->at(b).qd[i]), ends_hi = std::max(tr->at(a).qd[i], tr->at(b).qd[i]);
      interior_extrema += lo_qd < ends_lo - 1e-6 || hi_qd > ends_hi + 1e-6;
    }
  }
  EXPECT_GT(straddling, 150);
  EXPECT_GT(interior_extrema, 20) << "no interval with q'_d's extremum inside: the monotone case alone was tested";
}

}  // namespace
// The spectral-norm bound of a rectangular matrix (a block of the N bound's linear part is
// n x width, width up to 2n): at or above the largest singular value and close to it, for
// either orientation. (It once took the square n x n part only, and wrote past MatN.)
TEST(IntervalDynamics, SpectralUpperOfRectangularMatrices) {
  std::mt19937 rng(5);
  std::normal_distribution<double> nd;
  for (auto [rows, cols] : {std::pair{3, 12}, std::pair{12, 3}, std::pair{6, 6}, std::pair{6, 40}}) {
    Eigen::MatrixXd C(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) C(i, j) = nd(rng);
    const double sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(C).singularValues()(0);
    const double up = cdcsynth::spectral_upper_rect(C);
    EXPECT_GE(up, sigma) << rows << "x" << cols;
    EXPECT_LE(up, sigma * (1 + 1e-6)) << rows << "x" << cols;
  }
}
}  // namespace cdcsynth
