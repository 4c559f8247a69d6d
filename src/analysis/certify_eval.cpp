// Interval evaluation of (34)-(35); see certify_eval.hpp. Built with -ffp-contract=off
// (interval.hpp explains why).
#include "certify_eval.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <limits>
#include <Eigen/LU>
#include <stdexcept>
#include <type_traits>

#include "cdcsynth/io/errors.hpp"
#include "certify_norm.hpp"

namespace cdcsynth {

namespace {

// A form's value enclosure (the interval itself for Interval).
inline const Interval& value_of(const Interval& x) { return x; }
template <int K>
const Interval& value_of(const FirstOrder<K>& x) { return x.v; }
template <int K>
const Interval& value_of(const SecondOrder<K>& x) { return x.v; }
template <class T>
struct is_second_order : std::false_type {};
template <int K>
struct is_second_order<SecondOrder<K>> : std::true_type {};

// f(t) from enclosures of f, f' and f'' over t's range (each form's chain rule).
Interval compose(const Interval&, const Interval& f, const Interval&, const Interval&) { return f; }
template <int K>
FirstOrder<K> compose(const FirstOrder<K>& t, const Interval& f, const Interval& d1, const Interval&) {
  return FirstOrder<K>::gradient_scaled(t, f, d1);
}
template <int K>
SecondOrder<K> compose(const SecondOrder<K>& t, const Interval& f, const Interval& d1, const Interval& d2) {
  return SecondOrder<K>::apply(t, f, d1, d2);
}

// One joint of a natural cubic spline (SplineKnots) over [a, b], part of the segment
// [t_k, t_k+1]. There the third derivative (m_k+1 - m_k)/h is constant, q''_d is linear (its
// range the hull of its end values), q'_d quadratic and q_d cubic: each is monotone where the
// next derivative's range excludes 0 (the hull of its end values again), and otherwise also
// enclosed by its natural interval extension over [a, b].
struct SplineRanges {
  Interval q, qd, qdd, qddd;
};
SplineRanges spline_segment(const SplineKnots& sp, size_t k, int i, const Interval& a, const Interval& b) {
  const Interval tk(sp.t[k]), tk1(sp.t[k + 1]), h = tk1 - tk;
  const Interval q0(sp.q[k][i]), q1(sp.q[k + 1][i]), m0(sp.m2[k][i]), m1(sp.m2[k + 1][i]);
  const Interval one(1.0), three(3.0), six(6.0), h2 = sqr(h) / six;
  auto at = [&](const Interval& tau, Interval& q, Interval& qd, Interval& qdd) {
    const Interval A = (tk1 - tau) / h, B = (tau - tk) / h;
    q = A * q0 + B * q1 + ((A * sqr(A) - A) * m0 + (B * sqr(B) - B) * m1) * h2;
    qd = (q1 - q0) / h - (three * sqr(A) - one) * h * m0 / six + (three * sqr(B) - one) * h * m1 / six;
    qdd = A * m0 + B * m1;
  };
  SplineRanges r;
  Interval qa, qda, qdda, qb, qdb, qddb;
  at(a, qa, qda, qdda);
  at(b, qb, qdb, qddb);
  r.qddd = (m1 - m0) / h;
  r.qdd = hull(qdda, qddb);
  r.qd = hull(qda, qdb);
  r.q = hull(qa, qb);
  if (r.qdd.contains(0.0) || r.qd.contains(0.0)) {
    Interval qw, qdw, qddw;
    at(hull(a, b), qw, qdw, qddw);
    if (r.qdd.contains(0.0)) r.qd = hull(r.qd, qdw);
    if (r.qd.contains(0.0)) r.q = hull(r.q, qw);
  }
  return r;
}

}  // namespace

template <class S>
void desired_enclosure(const TrajectorySpec& spec, const Trajectory* trajectory, const S& t, VecNT<S>& q,
                       VecNT<S>& qd, VecNT<S>& qdd) {
  if (spec.type == "csv") {
    const SplineKnots* sp = trajectory ? trajectory->spline() : nullptr;
    if (!sp) throw InputError("trajectory.type", "a CSV trajectory's enclosure needs its spline (the problem's trajectory)");
    const int n = static_cast<int>(sp->q[0].size());
    q.resize(n), qd.resize(n), qdd.resize(n);
    // t's range, in [t_0, t_last] (the bounds take t in [0, T]; at T itself the last segment's
    // value, trajectory.cpp)
    const Interval tv = intersect(value_of(t), Interval(sp->t.front(), sp->t.back()));
    if (!(tv.lo <= tv.hi)) throw InputError("trajectory.file", "t lies outside the CSV trajectory's span");
    const size_t m = sp->t.size();
    // The segments [t_k, t_k+1] that meet t's range. Across a knot strictly inside it q''_d's
    // derivative jumps, so it has no second derivative to enclose there: a second-order form
    // gets the whole line for it (its gradient enclosure, the hull of the pieces', still holds:
    // q''_d is Lipschitz, and the narrowing by that entry then leaves the gradient as it is).
    size_t first = std::upper_bound(sp->t.begin(), sp->t.end(), tv.lo) - sp->t.begin();
    first = first == 0 ? 0 : first - 1;
    if (first > m - 2) first = m - 2;
    bool straddles = false;
    for (size_t k = first + 1; k + 1 < m && sp->t[k] <= tv.hi; ++k) straddles = straddles || sp->t[k] < tv.hi;
    for (int i = 0; i < n; ++i) {
      SplineRanges all;
      bool any = false;
      for (size_t k = first; k + 1 < m && sp->t[k] <= tv.hi; ++k) {
        const double a = std::max(tv.lo, sp->t[k]), b = std::min(tv.hi, sp->t[k + 1]);
        if (a > b) continue;
        const SplineRanges r = spline_segment(*sp, k, i, Interval(a), Interval(b));
        all = !any ? r : SplineRanges{hull(all.q, r.q), hull(all.qd, r.qd), hull(all.qdd, r.qdd), hull(all.qddd, r.qddd)};
        any = true;
      }
      q[i] = compose(t, all.q, all.qd, all.qdd);
      qd[i] = compose(t, all.qd, all.qdd, all.qddd);
      const double inf = std::numeric_limits<double>::infinity();
      qdd[i] = compose(t, all.qdd, all.qddd, straddles ? Interval(-inf, inf) : Interval(0.0));  // linear within a segment
    }
    return;
  }
  const int n = static_cast<int>(spec.q_init.size());
  q.resize(n), qd.resize(n), qdd.resize(n);
  const S T(spec.duration);
  const S u = t / T;  // t lies in [0, T]: the clamp of PointToPoint::at is the identity
  S p, dp, ddp;       // the profile and its time derivatives
  if (spec.type == "cycloidal") {
    const S two_pi = S(2.0) * S(pi_interval());
    const S a = two_pi * u;
    const S sn = sin(a), cs = cos(a);
    p = u - sn / two_pi;
    dp = (S(1.0) - cs) / T;
    ddp = two_pi * sn / (T * T);
  } else if (spec.type == "quintic") {
    p = u * u * u * (S(10.0) - S(15.0) * u + S(6.0) * u * u);
    dp = S(30.0) * square(u) * square(S(1.0) - u) / T;
    ddp = S(60.0) * u * (S(1.0) - S(3.0) * u + S(2.0) * u * u) / (T * T);
  } else {
    throw InputError("trajectory.type", "certified bounds support the cycloidal, quintic and csv "
                                        "profiles, not '" + spec.type + "'");
  }
  for (int i = 0; i < n; ++i) {
    const S dq = S(spec.q_final[i]) - S(spec.q_init[i]);
    q[i] = S(spec.q_init[i]) + p * dq;
    qd[i] = dp * dq;
    qdd[i] = ddp * dq;
  }
}

template <class S>
DisturbanceEnclosure<S>::DisturbanceEnclosure(const DisturbanceProblem& problem)
    : pr(problem), plant(problem.model.template cast<S>()), data(problem.n),
      box_plant(problem.model.template cast<Interval>()), box_data(problem.n) {
  box_plant.gravity = Vec3T<Interval>(Interval(0.0), Interval(0.0), Interval(0.0));
  // quadratic_velocity encloses only Gamma(q)[w, w]: no friction (its viscous part is linear
  // in q', in the N bound's A(y) e'), and bias_torque never reads the armature (a = 0).
  box_plant.drive_train = false;
  for (int i = 0; i < pr.n; ++i)
    box_plant.armature[i] = box_plant.viscous[i] = box_plant.coulomb[i] = Interval(0.0);
  const int n = pr.n;
  D.resize(n, n), L.resize(n, n), dD.resize(n, n);
  this->n.resize(n), q.resize(n), qd.resize(n), qdd_d.resize(n), qdes.resize(n), h.resize(n),
      v.resize(n);
  payload_free = pr.uncertainty.payload_max > pr.uncertainty.payload_min;
}

namespace {
// m (|c|^2 1 - c c^T): the parallel-axis term, written per entry so that the interval
// enclosure does not subtract two enclosures of the same square.
template <class S>
Mat3T<S> parallel_axis(const S& m, const Vec3T<S>& c) {
  const S xx = square(c.x()), yy = square(c.y()), zz = square(c.z());
  Mat3T<S> r;
  r(0, 0) = m * (yy + zz), r(1, 1) = m * (xx + zz), r(2, 2) = m * (xx + yy);
  r(0, 1) = r(1, 0) = -(m * (c.x() * c.y()));
  r(0, 2) = r(2, 0) = -(m * (c.x() * c.z()));
  r(1, 2) = r(2, 1) = -(m * (c.y() * c.z()));
  return r;
}
}  // namespace

// DisturbanceEvaluator::set_plant over enclosures. The payload (a point mass at the tool
// frame) is added as a part about the body origin, I_o = I_c + m0 [c] + P [tool] with
// first moment m0 c + P tool: the same numbers set_plant computes through the new centre
// of mass (parallel-axis theorem both ways), without the division by m0 + P.
template <class S>
void DisturbanceEnclosure<S>::set_plant(const S* relative, const S& payload) {
  const int nb = pr.n;
  std::array<S, kMaxDof> m;
  std::array<Vec3T<S>, kMaxDof> c, pp;
  std::array<Mat3T<S>, kMaxDof> I;
  for (int i = 0; i < nb; ++i) {
    m[i] = S(pr.mass[i]);
    c[i] = pr.com[i].template cast<S>();
    pp[i] = pr.placement_p[i].template cast<S>();
    I[i] = pr.inertia_com[i].template cast<S>();
  }
  Vec3T<S> tool = pr.tool_p.template cast<S>();
  // The drive train (armature on D's diagonal, friction in h) scaled as set_plant does.
  std::array<S, kMaxDof> arm, vis, cou;
  for (int i = 0; i < nb; ++i) arm[i] = S(pr.armature[i]), vis[i] = S(pr.viscous[i]), cou[i] = S(pr.coulomb[i]);
  for (int k = 0; k < pr.p; ++k) {
    const UncertainParameter& par = pr.uncertainty.parameters[k];
    const S f = S(1.0) + relative[k];
    switch (par.kind) {
      case ParameterKind::Mass: m[par.body] = m[par.body] * f; break;
      case ParameterKind::Inertia: I[par.body] = I[par.body] * f; break;
      case ParameterKind::Length:
        c[par.body] = c[par.body] * f;
        if (par.body + 1 < nb) pp[par.body + 1] = pp[par.body + 1] * f; else tool = tool * f;
        break;
      // armature_i (1 + rel) enters D (35), viscous_i (1 + rel) q'_i and the Coulomb term h (34).
      case ParameterKind::Armature: arm[par.body] = arm[par.body] * f; break;
      case ParameterKind::Viscous: vis[par.body] = vis[par.body] * f; break;
      case ParameterKind::Coulomb: cou[par.body] = cou[par.body] * f; break;
    }
  }
  const bool with_payload = payload_free || pr.uncertainty.payload_min > 0;
  for (int i = 0; i < nb; ++i) {
    // Read by mass_matrix and bias_torque when plant.drive_train (as the double plant's
    // model.drive_train: pr.model's, copied by cast()).
    plant.armature[i] = arm[i], plant.viscous[i] = vis[i], plant.coulomb[i] = cou[i];
    plant.p_placement[i] = pp[i];
    Mat3T<S> Io = I[i] + parallel_axis(m[i], c[i]);
    Vec3T<S> h1 = m[i] * c[i];
    S mt = m[i];
    if (with_payload && i == nb - 1) {
      Io += parallel_axis(payload, tool);
      h1 += payload * tool;
      mt = m[i] + payload;
    }
    plant.mass[i] = mt;
    plant.first_moment[i] = h1;
    plant.com[i] = c[i];  // not read by (34)-(35): mass matrix and RNEA use first_moment
    plant.inertia_origin[i] = Io;
  }
}

namespace {
// value <- value intersected with centre + sum_k g_k [-r_k, r_k] (both enclose the function).
inline void narrow(Interval&, const Interval&, const double*, int) {}
template <class F>  // FirstOrder<K>, SecondOrder<K>
void narrow(F& f, const Interval& centre, const double* radius, int m) {
  Interval mv = centre;
  for (int k = 0; k < m; ++k) mv += f.g[k] * Interval(-radius[k], radius[k]);
  f.v = intersect(f.v, mv);
}
}  // namespace

namespace {
// T X T^-1 for the upper triangular T and its interval inverse, with `left` = T or T C.
MatNT<Interval> conjugate(const MatNT<Interval>& left, const MatNT<Interval>& X, const MatNT<Interval>& Tinv) {
  const int n = static_cast<int>(X.rows());
  MatNT<Interval> Y(n, n), W(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Interval acc(0.0);
      for (int k = 0; k < n; ++k) acc += left(i, k) * X(k, j);
      Y(i, j) = acc;
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Interval acc(0.0);
      for (int k = 0; k <= j; ++k) acc += Y(i, k) * Tinv(k, j);
      W(i, j) = acc;
    }
  return W;
}

// I - C X, enclosed.
MatNT<Interval> identity_minus(const MatN& C, const MatNT<Interval>& X) {
  const int n = static_cast<int>(X.rows());
  MatNT<Interval> E(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Interval acc(i == j ? 1.0 : 0.0);
      for (int k = 0; k < n; ++k) acc -= Interval(C(i, k)) * X(k, j);
      E(i, j) = acc;
    }
  return E;
}

// E = I - C [A], intersected with the mean-value form (I - C A(c)) - sum_k (C G_k) [-r_k, r_k].
void residual_enclosure(const MatNT<Interval>& A, const MatN& C, const MatNT<Interval>* centre,
                        const std::vector<MatNT<Interval>>* gradients, const double* radius,
                        MatNT<Interval>& E) {
  const int n = static_cast<int>(A.rows());
  E = identity_minus(C, A);
  if (!(centre && gradients && radius)) return;
  // Each term keeps its coordinate's direction (see certify_eval.hpp).
  const MatNT<Interval> E0 = identity_minus(C, *centre);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Interval acc = E0(i, j);
      for (size_t k = 0; k < gradients->size(); ++k) {
        if (!(radius[k] > 0)) continue;
        Interval cg(0.0);
        for (int l = 0; l < n; ++l) cg += Interval(C(i, l)) * (*gradients)[k](l, j);
        acc -= cg * Interval(-radius[k], radius[k]);
      }
      E(i, j) = intersect(E(i, j), acc);
    }
}

// The upper Cholesky factor T of M and an enclosure of T^-1 (interval back substitution);
// false when M is not numerically positive definite.
bool weighting(const MatN& M, MatN& T, MatNT<Interval>& Tinv) {
  const int n = static_cast<int>(M.rows());
  const Eigen::LLT<MatN> llt(M);
  if (llt.info() != Eigen::Success) return false;
  T = llt.matrixU();
  Tinv.resize(n, n);
  for (int j = 0; j < n; ++j)  // column j of T^-1: T x = e_j, T upper triangular
    for (int i = n - 1; i >= 0; --i) {
      Interval acc(i == j ? 1.0 : 0.0);
      for (int k = i + 1; k < n; ++k) acc -= Interval(T(i, k)) * Tinv(k, j);
      Tinv(i, j) = acc / Interval(T(i, i));
    }
  return true;
}

MatNT<Interval> as_interval(const MatN& X) {
  MatNT<Interval> Y(X.rows(), X.cols());
  for (int i = 0; i < X.rows(); ++i)
    for (int j = 0; j < X.cols(); ++j) Y(i, j) = Interval(X(i, j));
  return Y;
}
}  // namespace

bool Preconditioner::init(const MatNT<Interval>& A, const MatNT<Interval>* centre,
                          const std::vector<MatNT<Interval>>* gradients, const double* radius) {
  const int n = static_cast<int>(A.rows());
  inverse_ok_ = false;
  MatN mid(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (!A(i, j).finite()) return false;
      mid(i, j) = A(i, j).mid();
    }
  C = mid.inverse();
  if (!C.allFinite()) return false;
  residual_enclosure(A, C, centre, gradients, radius, E);
  Interval worst(0.0);
  for (int i = 0; i < n; ++i) {
    Interval row(0.0);
    for (int j = 0; j < n; ++j) row += Interval(E(i, j).mag());
    worst = Interval(std::max(worst.hi, row.hi));
  }
  eps = worst.hi;
  two_norm = false, weighted = false;
  if (eps < 1.0) return true;
  const double e2 = spectral_upper(E);
  if (e2 < 1.0) {
    eps = e2, two_norm = true;
    return true;
  }
  // The norm ||x||_T = ||T x||_2 with T the upper Cholesky factor of mid(A) (mid A ~ T^T T):
  // T E T^-1 ~ -T^-T dA T^-1 is the perturbation relative to A, which stays small where A is
  // badly scaled (puma560: diagonal entries from 1e-4 to 3 kg m^2) and ||E||_inf, ||E||_2 do
  // not. T^-1 is enclosed by interval back substitution, so eps >= ||T E' T^-1||_2 for every
  // E' in E, and ||x||_T <= ||C b||_T / (1 - eps) as before.
  double best = std::numeric_limits<double>::infinity();
  if (weighting(mid, T, Tinv)) best = spectral_upper(conjugate(as_interval(T), E, Tinv));
  if (centre && gradients && radius) {
    // The same norm built on the centre, C = A(c)^-1 and T from A(c), with each coordinate's
    // direction kept. T E T^-1 above is an interval product of the entrywise enclosure E, which
    // multiplies E's widths by |T| and |T^-1|: on a badly scaled D (puma560) many times the
    // relative perturbation itself. With the mean value theorem, A(z) = A(c) + sum_k G'_k (z_k -
    // c_k) for some G'_k in the gradient enclosure G_k (convex), so for every z of the box
    //   ||T E(z) T^-1|| <= ||T (I - C A(c)) T^-1|| + sum_k r_k ||T C mid(G_k) T^-1||
    //                      + ||T C S|| ||S^-1 (sum_k r_k rad G_k) S^-1|| ||S T^-1||
    // (S = diag(sqrt(A(c)_ii)) a Jacobi scaling; the spectral norm of a matrix is at most that of
    // any entrywise bound of its magnitudes). T C mid(G_k) T^-1 ~ T^-T dA/dz_k T^-1 is the
    // relative change of A along z_k, and T C S ~ T^-T S, S T^-1 have the norm 1/sqrt(lambda_min)
    // of the Jacobi-scaled A(c): both small where only A's scaling is poor.
    MatN Mc(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Mc(i, j) = (*centre)(i, j).mid();
    MatN T2, C2 = Mc.inverse();
    MatNT<Interval> Tinv2, E2;
    if (C2.allFinite() && weighting(Mc, T2, Tinv2)) {
      residual_enclosure(A, C2, centre, gradients, radius, E2);
      const MatNT<Interval> T2i = as_interval(T2);
      double e = spectral_upper(conjugate(T2i, E2, Tinv2));
      MatNT<Interval> TC(n, n), TCS(n, n), ST(n, n), P(n, n);
      std::vector<double> sc(n);
      for (int i = 0; i < n; ++i) sc[i] = std::sqrt(std::max(Mc(i, i), 0.0));
      bool scaled = true;
      for (int i = 0; i < n; ++i) scaled = scaled && sc[i] > 0 && std::isfinite(sc[i]);
      if (scaled) {
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            Interval acc(0.0);
            for (int k = i; k < n; ++k) acc += Interval(T2(i, k)) * Interval(C2(k, j));
            TC(i, j) = acc;
            TCS(i, j) = acc * Interval(sc[j]);
            ST(i, j) = Interval(sc[i]) * Tinv2(i, j);
          }
        Interval total(spectral_upper(conjugate(T2i, identity_minus(C2, *centre), Tinv2)));
        // The first-order part sum_k (z_k - c_k) W_k, W_k = T C mid(G_k) T^-1: by the triangle
        // inequality (sum_k r_k ||W_k||_2), or by its Frobenius norm, whose square is the
        // quadratic form of the Gram matrix <W_k, W_l> over the box (sum_kl r_k r_l |<W_k, W_l>|),
        // far smaller when the coordinates move different parts of A; the smaller is taken.
        std::vector<MatN> Wm;
        std::vector<double> Wr;
        Interval tri(0.0), radpart(0.0);
        MatNT<Interval> Grs(n, n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) Grs(i, j) = Interval(0.0);
        for (size_t k = 0; k < gradients->size(); ++k) {
          if (!(radius[k] > 0)) continue;
          const MatNT<Interval>& G = (*gradients)[k];
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
              const double g = G(i, j).mid();
              P(i, j) = Interval(g);
              const double rg = radius_about(G(i, j), g);
              Grs(i, j) += Interval(rg) * Interval(radius[k]);
            }
          const MatNT<Interval> W = conjugate(TC, P, Tinv2);
          tri += Interval(spectral_upper(W)) * Interval(radius[k]);
          MatN wm(n, n);
          Interval wr(0.0);
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
              wm(i, j) = W(i, j).mid();
              wr += sqr(Interval(radius_about(W(i, j), wm(i, j))));
            }
          radpart += sqrt(wr) * Interval(radius[k]);
          Wm.push_back(wm);
          Wr.push_back(radius[k]);
        }
        Interval gram(0.0);
        for (size_t a = 0; a < Wm.size(); ++a)
          for (size_t b = a; b < Wm.size(); ++b) {
            Interval dot(0.0);
            for (int i = 0; i < n; ++i)
              for (int j = 0; j < n; ++j) dot += Interval(Wm[a](i, j)) * Interval(Wm[b](i, j));
            gram += Interval(dot.mag()) * Interval(Wr[a]) * Interval(Wr[b]) * Interval(a == b ? 1.0 : 2.0);
          }
        const Interval fro = sqrt(gram) + radpart;
        total += Interval(std::min(tri.hi, fro.hi));
        MatN Gs(n, n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) Gs(i, j) = (Interval(Grs(i, j).hi) / (Interval(sc[i]) * Interval(sc[j]))).hi;
        total += Interval(spectral_upper(TCS)) * Interval(spectral_upper(Gs)) * Interval(spectral_upper(ST));
        e = std::min(e, total.hi);
      }
      if (e < best) {
        best = e;
        C = C2, E = E2, T = T2, Tinv = Tinv2;
      }
    }
  }
  if (!(best < 1.0)) return false;
  eps = best, weighted = true;
  // ||(T^-1)_i,:||_2 rounded up, once: every solve multiplies it by its norm bound.
  tinv_row.resize(n);
  for (int i = 0; i < n; ++i) {
    Interval row(0.0);
    for (int k = 0; k < n; ++k) row += sqr(Interval(Tinv(i, k).mag()));
    tinv_row[i] = sqrt(row).hi;
  }
  return true;
}

void Preconditioner::solve(const VecNT<Interval>& b, VecNT<Interval>& x) const {
  inverse();  // once per init(): the second start below needs E [A^-1]
  solve_from(b, x, true);
}

void Preconditioner::solve_from(const VecNT<Interval>& b, VecNT<Interval>& x, bool start) const {
  const int n = static_cast<int>(C.rows());
  VecNT<Interval> y(n);
  double ymax = 0;
  for (int i = 0; i < n; ++i) {
    Interval acc(0.0);
    for (int k = 0; k < n; ++k) acc += scale(C(i, k), b[k]);
    y[i] = acc;
    ymax = two_norm ? (Interval(ymax) + sqr(Interval(acc.mag()))).hi : std::max(ymax, acc.mag());
  }
  if (two_norm) ymax = sqrt(Interval(ymax)).hi;  // ||C b||_2, rounded up
  double rv[kMaxDof], dev[kMaxDof];  // per solve, in the box loop: no heap
  if (weighted) {
    // ||C b||_T = ||T y||_2 over the box of y; then |x_i| <= ||(T^-1)_i,:||_2 ||x||_T.
    Interval ty(0.0);
    for (int i = 0; i < n; ++i) {
      Interval acc(0.0);
      for (int k = i; k < n; ++k) acc += Interval(T(i, k)) * y[k];
      ty += sqr(Interval(acc.mag()));
    }
    const Interval R = sqrt(ty) / (Interval(1.0) - Interval(eps));
    // x - y = E x for the one E of the system, so ||T (x - y)||_2 <= ||T E T^-1|| ||T x|| <= eps R
    // and |x_i - y_i| <= ||(T^-1)_i,:||_2 eps R: a second enclosure, narrow when eps is.
    for (int i = 0; i < n; ++i) {
      rv[i] = (Interval(tinv_row[i]) * Interval(R.hi)).hi;
      dev[i] = (Interval(tinv_row[i]) * Interval(eps) * Interval(R.hi)).hi;
    }
  } else {
    const double r = (Interval(ymax) / (Interval(1.0) - Interval(eps))).hi;
    for (int i = 0; i < n; ++i) rv[i] = r;
  }
  x.resize(n);
  for (int i = 0; i < n; ++i) {
    Interval acc = y[i];
    for (int j = 0; j < n; ++j) acc += symmetric(E(i, j), rv[j]);
    x[i] = intersect(acc, Interval(-rv[i], rv[i]));
    if (weighted) x[i] = intersect(x[i], y[i] + Interval(-dev[i], dev[i]));
  }
  // A second start, x = C b + E A^-1 b in y + (E [A^-1]) b: for every A of the set, E = I - C A
  // and A^-1 lie in their enclosures. Where A^-1 b is much smaller than |A^-1| |b| the
  // refinement below narrows it further. Started from it, the refinement takes 1.8 steps on
  // average instead of 4.0 (paper3dof, split N, 10 ms; tight N at 50 ms: 2.6 instead of 7.9;
  // a temporary count, not kept). Measured: the same or slightly smaller bounds, tight N 10 %
  // and puma560's N 11 % faster at the same budget.
  if (start && inverse_ok_)
    for (int i = 0; i < n; ++i) {
      Interval acc = y[i];
      for (int j = 0; j < n; ++j) acc += start_(i, j) * b[j];
      x[i] = intersect(x[i], acc);
    }
  // Refinement steps x <- (y + E x) intersected with x: every step keeps the solution (x = y + E x
  // holds for it), and componentwise they shrink far below the norm ball above where E is small
  // but the scaling poor (puma560's wrist rows: the ball's radius there is ||T^-1_i|| R, set by
  // the large joints). Until a step narrows the total width by less than 1 %, at most 10.
  VecNT<Interval> x2(n);
  double width = 0;
  for (int i = 0; i < n; ++i) width += x[i].hi - x[i].lo;
  for (int step = 0; step < 10; ++step) {
    double w2 = 0;
    for (int i = 0; i < n; ++i) {
      Interval acc = y[i];
      for (int j = 0; j < n; ++j) acc += E(i, j) * x[j];
      x2[i] = intersect(acc, x[i]);
      w2 += x2[i].hi - x2[i].lo;
    }
    x = x2;
    if (!(w2 < 0.99 * width)) break;
    width = w2;
  }
}

namespace {
// t += f x over m columns (ends in separate arrays), vectorised over the columns; a double f
// (an exact point) takes two products per entry instead of four, with the same result.
template <class T>
void add_product(const T& f, const double* __restrict__ xl, const double* __restrict__ xh, int m,
                 double* __restrict__ tl, double* __restrict__ th) {
  for (int k = 0; k < m; ++k) {
    double pl, ph;
    if constexpr (std::is_same<T, double>::value) {
      const double p1 = f * xl[k], p2 = f * xh[k];
      pl = interval_detail::down(std::min(p1, p2)), ph = interval_detail::up(std::max(p1, p2));
    } else {
      interval_detail::mul(f.lo, f.hi, xl[k], xh[k], pl, ph);
    }
    interval_detail::add(tl[k], th[k], pl, ph, tl[k], th[k]);
  }
}
}  // namespace

void Preconditioner::solve_columns(int m, const double* blo, const double* bhi, double* xlo, double* xhi) const {
  const int n = static_cast<int>(C.rows());
  if (m > kMaxColumns || n > kMaxDof) throw std::logic_error("solve_columns: more columns or rows than its buffers hold");
  inverse();
  auto row = [m](const double* a, int i) { return a + static_cast<size_t>(i) * m; };
  auto row_mut = [m](double* a, int i) { return a + static_cast<size_t>(i) * m; };
  // y = C B, then x = y + (E [A^-1]) B
  double ylo[kMaxDof * kMaxColumns], yhi[kMaxDof * kMaxColumns], wlo[kMaxColumns], whi[kMaxColumns],
      w1[kMaxColumns], w2[kMaxColumns];
  for (int i = 0; i < n; ++i) {
    double *yl = row_mut(ylo, i), *yh = row_mut(yhi, i), *xl = row_mut(xlo, i), *xh = row_mut(xhi, i);
    for (int k = 0; k < m; ++k) yl[k] = 0.0, yh[k] = 0.0;
    for (int j = 0; j < n; ++j) add_product(C(i, j), row(blo, j), row(bhi, j), m, yl, yh);
    for (int k = 0; k < m; ++k) xl[k] = yl[k], xh[k] = yh[k];
    for (int j = 0; j < n; ++j) add_product(start_(i, j), row(blo, j), row(bhi, j), m, xl, xh);
  }
  // Refinement x <- (y + E x) intersected with x, in place row by row (Gauss-Seidel order: a row
  // uses the rows already narrowed in this step; each still contains the solution).
  for (int k = 0; k < m; ++k) {
    double w = 0;
    for (int i = 0; i < n; ++i) w += row(xhi, i)[k] - row(xlo, i)[k];
    w1[k] = w;
  }
  for (int step = 0; step < 10; ++step) {
    for (int k = 0; k < m; ++k) w2[k] = 0;
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < m; ++k) wlo[k] = row(ylo, i)[k], whi[k] = row(yhi, i)[k];
      for (int j = 0; j < n; ++j) add_product(E(i, j), row(xlo, j), row(xhi, j), m, wlo, whi);
      double *xl = row_mut(xlo, i), *xh = row_mut(xhi, i);
      for (int k = 0; k < m; ++k) {
        xl[k] = std::max(xl[k], wlo[k]), xh[k] = std::min(xh[k], whi[k]);
        w2[k] += xh[k] - xl[k];
      }
    }
    bool more = false;
    for (int k = 0; k < m; ++k) {
      more = more || w2[k] < 0.99 * w1[k];
      w1[k] = w2[k];
    }
    if (!more) break;
  }
}

const MatNT<Interval>& Preconditioner::inverse() const {
  if (inverse_ok_) return inverse_;
  const int n = static_cast<int>(C.rows());
  inverse_.resize(n, n);
  VecNT<Interval> unit(n), col(n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) unit[i] = Interval(i == j ? 1.0 : 0.0);
    solve_from(unit, col, false);
    inverse_.col(j) = col;
  }
  start_.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Interval acc(0.0);
      for (int k = 0; k < n; ++k) acc += E(i, k) * inverse_(k, j);
      start_(i, j) = acc;
    }
  inverse_ok_ = true;
  return inverse_;
}

template <class S>
bool DisturbanceEnclosure<S>::evaluate(const S* x, int k, bool need_n,
                                       const DisturbanceEnclosure<Interval>* centre,
                                       const double* radius, int m) {
  const int nn = pr.n;
  const SearchLayout at = pr.layout();
  const S *e = x + at.e(), *edot = x + at.edot(), *s = x + at.s();
  desired_enclosure(pr.trajectory_spec, pr.trajectory.get(), x[at.time()], qdes, qd, qdd_d);
  set_plant(x + at.relative(), x[at.payload()]);
  qd_des = qd;
  for (int i = 0; i < nn; ++i) {
    q[i] = qdes[i] + e[i];
    qd[i] = qd[i] + edot[i];
  }
  D = mass_matrix(plant, data, q);
  if (centre)
    for (int i = 0; i < nn; ++i)
      for (int j = 0; j < nn; ++j) narrow(D(i, j), centre->D(i, j), radius, m);
  // D^-1 b on the box. Interval scalar: interval Cholesky (success proves D positive
  // definite). First-order boxes with a centre: the preconditioned solve for the value and
  // for each derivative, d(D^-1 b) = D^-1 (db - dD D^-1 b); D is positive definite at the
  // centre (its interval Cholesky succeeded) and nonsingular on the connected box (eps < 1),
  // so positive definite on the whole box.
  preconditioned = false;
  if constexpr (!std::is_same<S, Interval>::value) {
    if (centre) {
      MatNT<Interval> Dv(nn, nn), Dc(nn, nn);
      std::vector<MatNT<Interval>> grads(m, MatNT<Interval>(nn, nn));
      for (int i = 0; i < nn; ++i)
        for (int j = 0; j < nn; ++j) {
          Dv(i, j) = D(i, j).v;
          Dc(i, j) = centre->D(i, j);
          for (int kk = 0; kk < m; ++kk) grads[kk](i, j) = D(i, j).g[kk];
        }
      if (!pre.init(Dv, &Dc, &grads, radius)) return false;
      preconditioned = true;
    }
  }
  m_ = m;
  if (radius) radius_.assign(radius, radius + m);
  else radius_.clear();
  if (!preconditioned && !interval_cholesky(D, L)) return false;
  resample(k, centre);
  if (!need_n) return true;
  if (coulomb_split && plant.drive_train) {
    // The Coulomb term at q'_d: h = h without it at (q, q'_d + e') + c phi(q'_d) (the same
    // formula as friction_torque); the rest, c (phi(q'_d + e') - phi(q'_d)), is coulomb_remainder's.
    const std::array<S, kMaxDof> cou = plant.coulomb;
    for (int i = 0; i < nn; ++i) plant.coulomb[i] = S(0.0);
    h = bias_torque(plant, data, q, qd);
    plant.coulomb = cou;
    for (int i = 0; i < nn; ++i)
      h[i] = h[i] + cou[i] * (qd_des[i] / sqrt(square(qd_des[i]) + square(plant.coulomb_velocity)));
  } else {
    h = bias_torque(plant, data, q, qd);
  }
  if (centre)
    for (int i = 0; i < nn; ++i) narrow(h[i], centre->h[i], radius, m);
  // (34), corrected: dD [q''bar_d - Kv e' - Kp e - ks s] + [q''bar_d - q''_d] + D^-1 [h^_d - h]
  // The held sample's q''bar_d and h^_d: sample k's, or their hulls over k..held_last.
  Interval qb[kMaxDof], hb[kMaxDof];  // per box: no heap
  for (int i = 0; i < nn; ++i) qb[i] = Interval(pr.qddbar[k][i]), hb[i] = Interval(pr.hhat[k][i]);
  for (int kk = k + 1; kk <= held_last; ++kk)
    for (int i = 0; i < nn; ++i) qb[i] = hull(qb[i], Interval(pr.qddbar[kk][i])), hb[i] = hull(hb[i], Interval(pr.hhat[kk][i]));
  for (int i = 0; i < nn; ++i)
    v[i] = S(qb[i]) - S(pr.kv[i]) * edot[i] - S(pr.kp[i]) * e[i] - S(pr.ks) * s[i];
  VecNT<S> r(nn);
  for (int i = 0; i < nn; ++i) r[i] = S(hb[i]) - h[i];
  solve(r, centre ? &centre->Dinv_r : nullptr);
  Dinv_r = r;
  for (int i = 0; i < nn; ++i) {
    S acc = S(qb[i]) - qdd_d[i] + r[i];
    for (int j = 0; j < nn; ++j) acc += dD(i, j) * v[j];
    n[i] = acc;
    if (centre) narrow(n[i], centre->n[i], radius, m);
  }
  return true;
}

template <class S>
void DisturbanceEnclosure<S>::columns_rhs(const VecNT<S>& b, const VecNT<Interval>& x, int m) const {
  using interval_detail::mul;
  using interval_detail::sub;
  const int nn = pr.n;
  if constexpr (!std::is_same<S, Interval>::value) {  // an Interval has no gradients
  // row i, column k: b_i,k - sum_l D_il,k x_l
  for (int i = 0; i < nn; ++i) {
    double* rl = rlo_ + i * m;
    double* rh = rhi_ + i * m;
    for (int k = 0; k < m; ++k) rl[k] = b[i].g.lo[k], rh[k] = b[i].g.hi[k];
    for (int l = 0; l < nn; ++l) {
      const auto& g = D(i, l).g;
      const Interval xl = x[l];
      for (int k = 0; k < m; ++k) {
        double pl, ph;
        mul(g.lo[k], g.hi[k], xl.lo, xl.hi, pl, ph);
        sub(rl[k], rh[k], pl, ph, rl[k], rh[k]);
      }
    }
  }
  }
}

template <class S>
void DisturbanceEnclosure<S>::solve(VecNT<S>& b, const VecNT<Interval>* at_centre) const {
  const int nn = pr.n;
  const int m = m_;
  if constexpr (!std::is_same<S, Interval>::value) {
    if (preconditioned) {
      VecNT<Interval> bv(nn), xv(nn);
      for (int i = 0; i < nn; ++i) bv[i] = b[i].v;
      pre.solve(bv, xv);
      if (at_centre && static_cast<int>(radius_.size()) == m) {
        // The slope form from the centre c: D(z) x(z) = b(z) and D(c) x(c) = b(c) give
        //   x(z) - x(c) = D(z)^-1 [(b(z) - b(c)) - (D(z) - D(c)) x(c)]
        //              = sum_k D(z)^-1 (b_k - D_k x(c)) (z_k - c_k)
        // with b_k, D_k in the box's gradient enclosures (mean value theorem). x(c) is
        // narrow, so b_k - D_k x(c) is far narrower than b_k - D_k x(z) over the box, and the
        // value enclosure (used by every derivative below) with it.
        // All m columns in one solve_columns (vectorised over the columns).
        columns_rhs(b, *at_centre, m);
        pre.solve_columns(m, rlo_, rhi_, xlo_, xhi_);
        VecNT<Interval> mv = *at_centre;
        for (int kk = 0; kk < m; ++kk) {
          if (!(radius_[kk] > 0)) continue;
          for (int i = 0; i < nn; ++i) mv[i] += symmetric(Interval(xlo_[i * m + kk], xhi_[i * m + kk]), radius_[kk]);
        }
        for (int i = 0; i < nn; ++i) xv[i] = intersect(xv[i], mv[i]);
      }
      // The derivatives D^-1 (b_k - D_k x) over the box, every column at once.
      columns_rhs(b, xv, m);
      pre.solve_columns(m, rlo_, rhi_, xlo_, xhi_);
      for (int i = 0; i < nn; ++i)
        for (int kk = 0; kk < m; ++kk) b[i].g[kk] = Interval(xlo_[i * m + kk], xhi_[i * m + kk]);
      if constexpr (is_second_order<S>::value) {
        // Differentiating D x = b twice: D x_kl = b_kl - D_kl x - D_k x_l - D_l x_k, with the
        // gradients x_k just enclosed (b[].g now holds them) and every factor over the box.
        // Each x_kl is [D^-1] times its right-hand side: one product with the box's inverse
        // enclosure instead of a preconditioned solve per pair (K(K+1)/2 of them). The
        // Hessian enters the bounds only through the centred gradients' remainder; measured on
        // paper3dof (split N, 10 ms) it converged in 12 255 boxes against 12 273 with a solve
        // per pair, and puma560's N took a third less time for the same bound.
        // The pairs (k, l >= k) of one row k are contiguous in h, so each step below is a loop
        // over l (vectorised); the operations per entry are those of
        //   rhs_i = b_i,kl - sum_j (D_ij,kl x_j + D_ij,k x_j,l + D_ij,l x_j,k),  x_i,kl = sum_j [D^-1]_ij rhs_j.
        using interval_detail::add;
        using interval_detail::mul;
        using interval_detail::sub;
        const MatNT<Interval>& inv = pre.inverse();
        constexpr int K = static_cast<int>(decltype(b[0].g)::size());
        double rl[kMaxDof][K], rh[kMaxDof][K];
        for (int k = 0; k < K; ++k) {
          const int row = S::row_start(k);
          if (k >= m) {
            for (int i = 0; i < nn; ++i)
              for (int l = k; l < K; ++l) b[i].h.lo[row + l] = 0.0, b[i].h.hi[row + l] = 0.0;
            continue;
          }
          for (int i = 0; i < nn; ++i) {
            for (int l = k; l < m; ++l) rl[i][l] = b[i].h.lo[row + l], rh[i][l] = b[i].h.hi[row + l];
            for (int j = 0; j < nn; ++j) {
              const S& dij = D(i, j);
              const Interval x = xv[j], dk = dij.g[k], xk = b[j].g[k];
              const double *dhl = dij.h.lo + row, *dhh = dij.h.hi + row, *bgl = b[j].g.lo, *bgh = b[j].g.hi;
              for (int l = k; l < m; ++l) {
                double l1, h1, l2, h2, l3, h3, l4, h4;
                mul(dhl[l], dhh[l], x.lo, x.hi, l1, h1);              // D_ij,kl x_j
                mul(dk.lo, dk.hi, bgl[l], bgh[l], l2, h2);            // D_ij,k x_j,l
                add(l1, h1, l2, h2, l3, h3);
                mul(dij.g.lo[l], dij.g.hi[l], xk.lo, xk.hi, l1, h1);  // D_ij,l x_j,k
                add(l3, h3, l1, h1, l4, h4);
                sub(rl[i][l], rh[i][l], l4, h4, rl[i][l], rh[i][l]);
              }
            }
          }
          for (int i = 0; i < nn; ++i) {
            double* ol = b[i].h.lo + row;
            double* oh = b[i].h.hi + row;
            for (int l = k; l < K; ++l) ol[l] = 0.0, oh[l] = 0.0;
            for (int j = 0; j < nn; ++j) add_product(inv(i, j), rl[j] + k, rh[j] + k, m - k, ol + k, oh + k);
          }
        }
        for (int i = 0; i < nn; ++i) b[i].order = 2, b[i].mask = S::kFull;
      }
      for (int i = 0; i < nn; ++i) {
        b[i].v = xv[i];
        for (int kk = m; kk < static_cast<int>(b[i].g.size()); ++kk) b[i].g[kk] = Interval(0.0);
      }
      return;
    }
  }
  interval_cholesky_solve(L, b);
}

template <class S>
void DisturbanceEnclosure<S>::resample(int k, const DisturbanceEnclosure<Interval>* centre) {
  MatNT<Interval> Dh = pr.Dhat[k].template cast<Interval>();
  for (int kk = k + 1; kk <= held_last; ++kk)
    for (int i = 0; i < pr.n; ++i)
      for (int j = 0; j < pr.n; ++j) Dh(i, j) = hull(Dh(i, j), Interval(pr.Dhat[kk](i, j)));
  resample(Dh, centre);
}

template <class S>
void DisturbanceEnclosure<S>::resample(const MatNT<Interval>& Dh, const DisturbanceEnclosure<Interval>* centre) {
  const int nn = pr.n;
  // (35) as D^-1 (D^_d - D): the same matrix as D^-1 D^_d - I, with a much narrower
  // enclosure because D^_d - D is small where the model is close to the plant.
  for (int j = 0; j < nn; ++j) {
    VecNT<S> col(nn);
    for (int i = 0; i < nn; ++i) col[i] = S(Dh(i, j)) - D(i, j);
    if (centre) {
      const VecNT<Interval> cc = centre->dD.col(j);
      solve(col, &cc);
    } else {
      solve(col);
    }
    dD.col(j) = col;
  }
}

template <class S>
void DisturbanceEnclosure<S>::edot_coefficient(const VecN& scale, MatNT<S>& A,
                                                 const DisturbanceEnclosure<Interval>* centre) {
  const int nn = pr.n;
  A.resize(nn, nn);
  // Gravity cancels in the difference; in interval arithmetic it would not (the widths of
  // both evaluations add), so it is left out.
  const Vec3T<S> gravity = plant.gravity;
  plant.gravity = Vec3T<S>(S(0.0), S(0.0), S(0.0));
  // Held at q'_d under coulomb_split, the Coulomb term is the same in both evaluations.
  const std::array<S, kMaxDof> cou = plant.coulomb;
  if (coulomb_split)
    for (int i = 0; i < nn; ++i) plant.coulomb[i] = S(0.0);
  edot_solves.resize(nn, nn);
  for (int j = 0; j < nn; ++j) {
    VecNT<S> vp = qd, vm = qd;  // qd holds q'_d + e' of the last evaluate() (e' = 0 here)
    vp[j] = vp[j] + S(scale[j]);
    vm[j] = vm[j] - S(scale[j]);
    const VecNT<S> hp = bias_torque(plant, data, q, vp);
    const VecNT<S> hm = bias_torque(plant, data, q, vm);
    VecNT<S> col(nn);
    for (int i = 0; i < nn; ++i) col[i] = -((hp[i] - hm[i]) * S(0.5));
    if (centre && centre->edot_solves.cols() == nn) {
      const VecNT<Interval> cc = centre->edot_solves.col(j);
      solve(col, &cc);
    } else {
      solve(col);
    }
    edot_solves.col(j) = col;
    for (int i = 0; i < nn; ++i) A(i, j) = col[i] - dD(i, j) * S(pr.kv[j]) * S(scale[j]);
  }
  plant.gravity = gravity;
  plant.coulomb = cou;
}

namespace {
template <class S>
Vec3T<Interval> value_of(const Vec3T<S>& x) {
  return Vec3T<Interval>(value_of(x[0]), value_of(x[1]), value_of(x[2]));
}
template <class S>
Mat3T<Interval> value_of(const Mat3T<S>& x) {
  Mat3T<Interval> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = value_of(x(i, j));
  return r;
}
}  // namespace

// box_plant <- the value enclosure of the last evaluate()'s plant (its gravity stays zero);
// returns the enclosure of q.
template <class S>
VecNT<Interval> DisturbanceEnclosure<S>::load_box_plant() {
  const int nn = pr.n;
  VecNT<Interval> qv(nn);
  for (int i = 0; i < nn; ++i) {
    box_plant.p_placement[i] = value_of(plant.p_placement[i]);
    box_plant.mass[i] = value_of(plant.mass[i]);
    box_plant.com[i] = value_of(plant.com[i]);
    box_plant.first_moment[i] = value_of(plant.first_moment[i]);
    box_plant.inertia_origin[i] = value_of(plant.inertia_origin[i]);
    qv[i] = value_of(q[i]);
  }
  return qv;
}

template <class S>
bool DisturbanceEnclosure<S>::quadratic_velocity(const VecNT<Interval>& W, VecNT<Interval>& out) {
  if constexpr (std::is_same<S, Interval>::value) {
    return false;
  } else {
    if (!preconditioned) return false;
    const VecNT<Interval> qv = load_box_plant();
    const VecNT<Interval> b = bias_torque(box_plant, box_data, qv, W);  // Gamma(q)[W, W]
    pre.solve(b, out);
    return true;
  }
}

template <class S>
bool DisturbanceEnclosure<S>::quadratic_velocity_matrices(const VecN& scale, std::vector<MatNT<Interval>>& N) {
  if constexpr (std::is_same<S, Interval>::value) {
    return false;
  } else {
    if (!preconditioned) return false;
    const int nn = pr.n;
    const VecNT<Interval> qv = load_box_plant();
    auto bias = [&](int j, double sj, int k, double sk) {  // b(sj e_j + sk e_k), gravity zero
      VecNT<Interval> w(nn);
      for (int i = 0; i < nn; ++i) w[i] = Interval(0.0);
      w[j] = w[j] + Interval(sj);
      if (k >= 0) w[k] = w[k] + Interval(sk);
      return VecNT<Interval>(bias_torque(box_plant, box_data, qv, w));
    };
    std::vector<VecNT<Interval>> plus(nn);
    for (int j = 0; j < nn; ++j) plus[j] = bias(j, scale[j], -1, 0);
    // x_jk = D^-1 Gamma(q)[S e_j, S e_k] for every D, q of the box.
    N.assign(nn, MatNT<Interval>(nn, nn));
    for (int j = 0; j < nn; ++j)
      for (int k = j; k < nn; ++k) {
        VecNT<Interval> g(nn), x(nn);
        if (j == k) {
          const VecNT<Interval> minus = bias(j, -scale[j], -1, 0);
          for (int i = 0; i < nn; ++i) g[i] = (plus[j][i] + minus[i]) * Interval(0.5);
        } else {
          const VecNT<Interval> both = bias(j, scale[j], k, scale[k]);
          for (int i = 0; i < nn; ++i) g[i] = (both[i] - plus[j][i] - plus[k][i]) * Interval(0.5);
        }
        pre.solve(g, x);
        for (int i = 0; i < nn; ++i) N[i](j, k) = N[i](k, j) = x[i];
      }
    return true;
  }
}

template <class S>
bool DisturbanceEnclosure<S>::quadratic_velocity_ball(const VecN& scale, double radius, VecNT<Interval>& out) {
  std::vector<MatNT<Interval>> N;
  if (!quadratic_velocity_matrices(scale, N)) return false;
  const int nn = pr.n;
  out.resize(nn);
  const Interval r2 = sqr(Interval(radius));
  for (int i = 0; i < nn; ++i) {
    // z^T N_i z over ||z|| <= 1 ranges over [min(0, lambda_min), max(0, lambda_max)] (N_i symmetric)
    const Interval lam = symmetric_eigen_range(N[i]);
    out[i] = Interval((r2 * Interval(std::min(0.0, lam.lo))).lo, (r2 * Interval(std::max(0.0, lam.hi))).hi);
  }
  return true;
}

namespace {
// phi(v) = v / sqrt(v^2 + vs^2) at a point v (a double), enclosed.
Interval coulomb_phi(double v, const Interval& vs) {
  const Interval x(v);
  return x / sqrt(sqr(x) + sqr(vs));
}
// G(u) = phi(u + w) - phi(u) at a point u, enclosed (phi is increasing, so over the enclosure of
// u + w it lies between its values at the ends). phi'(v) = vs^2 / (v^2 + vs^2)^(3/2) is even and
// strictly decreasing in |v|, so G'(u) = phi'(u + w) - phi'(u) > 0 exactly where |u + w| < |u|,
// i.e. u < -w/2 (w > 0): G rises to its peak at u = -w/2 and falls after it.
Interval coulomb_step(double u, double w, const Interval& vs) {
  const Interval uw = Interval(u) + Interval(w);
  return Interval(coulomb_phi(uw.lo, vs).lo, coulomb_phi(uw.hi, vs).hi) - coulomb_phi(u, vs);
}
}  // namespace

template <class S>
void DisturbanceEnclosure<S>::coulomb_delta(const VecN& half_width, VecNT<Interval>& delta) const {
  const int nn = pr.n;
  const Interval vs = value_of(plant.coulomb_velocity);
  delta.resize(nn);
  for (int i = 0; i < nn; ++i) {
    const Interval c = value_of(plant.coulomb[i]);
    const double w = half_width[i];
    if (!plant.drive_train || (c.lo == 0 && c.hi == 0) || !(w > 0)) {
      delta[i] = Interval(0.0);
      continue;
    }
    // Over q'_d = v in [a, b] and e' in [-w, w] (phi increasing): for e' >= 0,
    // 0 <= phi(v + e') - phi(v) <= G(v) <= max_{[a, b]} G; for e' <= 0, phi(v + e') - phi(v) >=
    // phi(v - w) - phi(v) = -G(v - w) >= -max_{[a - w, b - w]} G. G is unimodal with its peak
    // at -w/2, so each maximum is at the point of the interval nearest to -w/2.
    const Interval qv = value_of(qd_des[i]);
    const double peak = -0.5 * w;  // exact
    const double uh = std::min(qv.hi, std::max(qv.lo, peak));
    const double ul = std::min((Interval(qv.hi) - Interval(w)).hi, std::max((Interval(qv.lo) - Interval(w)).lo, peak));
    const Interval gh = coulomb_step(uh, w, vs), gl = coulomb_step(ul, w, vs);
    delta[i] = c * Interval(-gl.hi, gh.hi);
  }
}

template <class S>
bool DisturbanceEnclosure<S>::coulomb_remainder(const VecN& half_width, VecNT<Interval>& out) const {
  if constexpr (std::is_same<S, Interval>::value) {
    return false;
  } else {
    if (!preconditioned) return false;
    VecNT<Interval> delta;
    coulomb_delta(half_width, delta);
    pre.solve(delta, out);
    return true;
  }
}

template <class S>
bool DisturbanceEnclosure<S>::coulomb_columns(const VecN& half_width, VecNT<Interval>& shift,
                                              MatNT<Interval>& cols) const {
  if constexpr (std::is_same<S, Interval>::value) {
    return false;
  } else {
    if (!preconditioned) return false;
    const int nn = pr.n;
    VecNT<Interval> delta, b(nn), x(nn);
    coulomb_delta(half_width, delta);
    for (int i = 0; i < nn; ++i) b[i] = Interval(delta[i].mid());
    pre.solve(b, shift);
    cols.resize(nn, nn);
    for (int j = 0; j < nn; ++j) {
      for (int i = 0; i < nn; ++i) b[i] = Interval(i == j ? radius_about(delta[j], delta[j].mid()) : 0.0);
      pre.solve(b, x);
      cols.col(j) = x;
    }
    return true;
  }
}

#define CDCSYNTH_CERTIFY_INSTANTIATE(S)                                                     \
  template void desired_enclosure(const TrajectorySpec&, const Trajectory*, const S&, VecNT<S>&, \
                                  VecNT<S>&, VecNT<S>&);                                   \
  template struct DisturbanceEnclosure<S>;
CDCSYNTH_CERTIFY_INSTANTIATE(Interval)
CDCSYNTH_CERTIFY_INSTANTIATE(FirstOrder<16>)
CDCSYNTH_CERTIFY_INSTANTIATE(FirstOrder<24>)
CDCSYNTH_CERTIFY_INSTANTIATE(FirstOrder<48>)
CDCSYNTH_CERTIFY_INSTANTIATE(FirstOrder<56>)
CDCSYNTH_CERTIFY_INSTANTIATE(SecondOrder<13>)
#undef CDCSYNTH_CERTIFY_INSTANTIATE

}  // namespace cdcsynth
