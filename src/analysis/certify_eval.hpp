#pragma once
// Interval enclosures of n (34) and dD (35) with exactly the semantics of
// DisturbanceEvaluator: the same perturbation of the plant (set_plant), the same held
// sample k, the same corrected (34). Scalars: Interval (natural extension / point
// enclosures) and FirstOrder<K> (value and gradient over a box). Internal to the library.
#include <vector>

#include "cdcsynth/analysis/disturbance.hpp"
#include "cdcsynth/dynamics/interval_algorithms.hpp"

namespace cdcsynth {

/// q_d, q'_d, q''_d over an interval of t (in [0, T]): a cycloidal or quintic profile from its
/// formula, a CSV trajectory from `trajectory`'s spline (SplineKnots, its numbers taken as exact
/// data; where t's range straddles a knot, q''_d's second derivative is the whole line, since its
/// third derivative jumps there).
template <class S>
void desired_enclosure(const TrajectorySpec& spec, const Trajectory* trajectory, const S& t, VecNT<S>& q,
                       VecNT<S>& qd, VecNT<S>& qdd);


/// Solutions of A x = b for every A in an interval matrix [A], by preconditioning with
/// C ~ mid(A)^-1: with E = I - C[A] and eps = ||E||_inf < 1, every solution satisfies
/// x = C b + E x, so ||x||_inf <= ||C b||_inf / (1 - eps) and x lies in C b + E [-r, r].
/// Interval Cholesky fails on boxes where D is close to singular in some direction (the
/// elbow of paper3dof) because it treats the entries as independent; this does not.
/// When ||E||_inf >= 1 the spectral norm is tried (it is smaller where C is ill-conditioned).
struct Preconditioner {
  /// False when eps >= 1: [A] is not proven to contain only nonsingular matrices.
  /// With `centre`, `gradients` and `radius` (the mean-value data of A(z) over a box of m
  /// coordinates: A(z) = A(c) + sum_k G_k (z_k - c_k) with A(c) in *centre, the gradient on the
  /// box in gradients[k] and |z_k - c_k| <= radius[k]), E is also enclosed as
  ///   (I - C A(c)) - sum_k (C G_k) [-r_k, r_k]
  /// and intersected with I - C [A]. Each term keeps its coordinate's direction, so the
  /// cancellation in C G_k = A^-1 dA/dz_k (a relative change of A) is not lost; I - C [A]
  /// multiplies |C| by the entrywise widths instead, which is far larger where A is
  /// ill-conditioned (paper3dof's arm near straight, and the payload's share of D).
  bool init(const MatNT<Interval>& A, const MatNT<Interval>* centre = nullptr,
            const std::vector<MatNT<Interval>>* gradients = nullptr, const double* radius = nullptr);
  void solve(const VecNT<Interval>& b, VecNT<Interval>& x) const;
  /// An enclosure of A^-1 for every A in [A]: column j is solve(e_j). Computed on the first
  /// call after init() and kept. [A^-1] b then encloses A^-1 b for every A in [A] and b in [b]
  /// (an interval matrix-vector product, one pass and no refinement steps).
  const MatNT<Interval>& inverse() const;
  /// solve() for m right-hand sides at once, column k of B (n x m, row-major ends: entry (i, k)
  /// at i * m + k) into X (same layout). Each column starts from C b + (E [A^-1]) b and is
  /// refined as in solve(), every column until none narrows by 1 % (at most 10 steps); extra
  /// steps only intersect further. The loops over the columns vectorise. B and X must not overlap.
  void solve_columns(int m, const double* blo, const double* bhi, double* xlo, double* xhi) const;
  static constexpr int kMaxColumns = 64;  // m <= kMaxColumns
  MatN C;
  MatNT<Interval> E;
  double eps = 1;
  /// True when eps is ||E||_2 (used when ||E||_inf >= 1 but ||E||_2 < 1: the same argument in
  /// the 2-norm, ||x||_inf <= ||x||_2 <= ||C b||_2 / (1 - eps)).
  bool two_norm = false;
  /// True when eps is ||T E T^-1||_2 (T the upper Cholesky factor of mid A), tried last: the
  /// bound then holds in the norm ||T x||_2 (see init).
  bool weighted = false;
  MatN T;
  MatNT<Interval> Tinv;
  VecN tinv_row;  // weighted: ||(T^-1)_i,:||_2, rounded up

 private:
  void solve_from(const VecNT<Interval>& b, VecNT<Interval>& x, bool start) const;
  mutable MatNT<Interval> inverse_, start_;  // start_ = E [A^-1]
  mutable bool inverse_ok_ = false;
};

template <class S>
struct DisturbanceEnclosure {
  explicit DisturbanceEnclosure(const DisturbanceProblem& problem);
  /// x: the full layout (SearchLayout: t, e, e', s, relative errors, payload) as enclosures; `sample`
  /// the held sample. False when D is not proven positive definite on x (outputs unset).
  /// For a first-order S, `centre` (an evaluation at the box centre, radii `radius` of the
  /// m gradient variables) narrows D and h to their mean-value enclosures before the
  /// Cholesky factorisation; ignored for Interval.
  bool evaluate(const S* x, int sample, bool need_n,
                const DisturbanceEnclosure<Interval>* centre = nullptr, const double* radius = nullptr,
                int m = 0);

  /// After evaluate() succeeded on a first-order box through the preconditioned solve: an
  /// enclosure of D^-1 Gamma(q)[w, w] for every D and q of the box and every w in W, the part
  /// of D^-1 h(q, q') quadratic in q' (h with gravity and friction zero is exactly
  /// Gamma(q)[q', q']; the armature is in D, viscous friction is linear in q' and so in the
  /// N bound's A(y) e'; Coulomb friction is neither, and is held at q'_d by coulomb_split).
  /// False otherwise (Interval scalar, or no preconditioner).
  bool quadratic_velocity(const VecNT<Interval>& W, VecNT<Interval>& out);
  /// The same over the ball w = scale .* z, ||z||_2 <= radius, handled exactly: with the
  /// symmetric matrices N_i = S (D^-1 Gamma)_i S of the quadratic form (polarisation of the
  /// bias torque with gravity zero: Gamma_jj = (b(e_j) + b(-e_j))/2, Gamma_jk = (b(e_j + e_k) -
  /// b(e_j) - b(e_k))/2, in which any term linear in q' cancels), |(D^-1 Gamma[w, w])_i| <=
  /// radius^2 ||N_i||_2. The bounding box of the ball used by quadratic_velocity is up to n
  /// times larger in a quadratic. out_i = [-bound_i, bound_i].
  bool quadratic_velocity_ball(const VecN& scale, double radius, VecNT<Interval>& out);
  /// The matrices of that quadratic form: N[i](j, k) encloses (D^-1 Gamma(q)[S e_j, S e_k])_i for
  /// every D, q of the box (S = diag(scale)), so (D^-1 Gamma[S z, S z])_i = z^T N_i z.
  bool quadratic_velocity_matrices(const VecN& scale, std::vector<MatNT<Interval>>& N);

  /// After evaluate() succeeded: dD (35) recomputed for held sample k on the same box (D, its
  /// factor or preconditioner and the box's radii are kept; n is not recomputed). `centre`: an
  /// enclosure at the box centre resampled to k first (it narrows the solves, as in evaluate).
  /// The paper variant's M and M_inf bound every held sample on one box of configurations.
  void resample(int k, const DisturbanceEnclosure<Interval>* centre = nullptr);
  /// The same for every D^_d in Dh (an enclosure, e.g. the hull of several samples' D^_d).
  void resample(const MatNT<Interval>& Dh, const DisturbanceEnclosure<Interval>* centre = nullptr);

  /// After evaluate() succeeded with need_n: the coefficient of e' in (34) at e' = 0 (the
  /// Jacobian dn/de' for e' scaled per joint by `scale`: column j is dn/de'_j times scale[j]),
  ///   A(y) = -dD K_v S - D^-1 dh/dq' S,
  /// with dh/dq' S e_j = (h(q, q'_d + scale_j e_j) - h(q, q'_d - scale_j e_j)) / 2, which is
  /// exact because h is quadratic in q' (Coriolis, centrifugal) plus terms linear in it
  /// (Coulomb friction is left out when coulomb_split, where it is held at q'_d and so cancels).
  /// For a first-order S the gradients in the box's coordinates come with it.
  /// `centre`: the same enclosure evaluated at the box centre, with its edot_coefficient()
  /// computed first (its solves narrow this box's, see solve()).
  void edot_coefficient(const VecN& scale, MatNT<S>& A, const DisturbanceEnclosure<Interval>* centre = nullptr);
  MatNT<S> edot_solves;  // edot_coefficient's D^-1 dh/dq' S columns (the centre's narrow a box's)

  /// The N bounds with Coulomb friction c_i phi(q'_i), phi(v) = v / sqrt(v^2 + v_s^2): when set,
  /// evaluate() and edot_coefficient() hold the Coulomb term's velocity at q'_d (without e'),
  /// so the n they enclose, n_c, is affine in s and affine plus quadratic in e' as the N bounds
  /// need (docs/analysis.md §4a); the true n is n_c - D^-1 Delta(e'),
  /// Delta_i = c_i (1 + rel_i) (phi(q'_d,i + e'_i) - phi(q'_d,i)), which coulomb_remainder() encloses.
  bool coulomb_split = false;
  /// After evaluate() succeeded on a first-order box through the preconditioned solve, with
  /// coulomb_split: out encloses D^-1 Delta(e') for every point of the box and every e' with
  /// |e'_i| <= half_width[i]. False otherwise.
  bool coulomb_remainder(const VecN& half_width, VecNT<Interval>& out) const;
  /// The same as the linear image it is: Delta = mid + sum_j rad_j t_j e_j (|t_j| <= 1), so
  /// D^-1 Delta lies in shift + sum_j t_j cols.col(j) with shift enclosing D^-1 mid and
  /// cols.col(j) enclosing D^-1 e_j rad_j over the box.
  bool coulomb_columns(const VecN& half_width, VecNT<Interval>& shift, MatNT<Interval>& cols) const;

  const DisturbanceProblem& pr;
  ModelTpl<S> plant;
  DataTpl<S> data;
  MatNT<S> D, L, dD;   // (35)
  VecNT<S> n;          // (34)
  VecNT<S> q, qd, qdd_d, qdes, h, v;
  VecNT<S> qd_des;     // q'_d of the last evaluate() (qd is q'_d + e')
  VecNT<S> Dinv_r;     // D^-1 (h^_d - h), the solve inside (34) (a first-order box narrows with the centre's)
  bool payload_free;   // the payload range is not a point (set_plant's payload > 0 branch)
  /// Held samples k..held_last at once (a box over several cells): with held_last > k,
  /// evaluate(x, k, ...) and resample(k) take q''bar_d, h^_d and D^_d as their hulls over those
  /// samples, so the enclosures hold for each of them (t then ranges over their cells' union).
  int held_last = -1;
  Preconditioner pre;  // first-order boxes: D^-1 on the box
  bool preconditioned = false;  // the last evaluate() used `pre`
  // solve(): the right-hand sides b_k - D_k x of every gradient column (row-major, i * m + k),
  // and their solutions
  void columns_rhs(const VecNT<S>& b, const VecNT<Interval>& x, int m) const;
  mutable double rlo_[kMaxDof * Preconditioner::kMaxColumns], rhi_[kMaxDof * Preconditioner::kMaxColumns];
  mutable double xlo_[kMaxDof * Preconditioner::kMaxColumns], xhi_[kMaxDof * Preconditioner::kMaxColumns];
  ModelTpl<Interval> box_plant;  // the plant's value enclosure, gravity zero (quadratic_velocity)
  DataTpl<Interval> box_data;

 private:
  void set_plant(const S* relative, const S& payload);
  /// b <- D^-1 b on the last evaluate()'s box or point (gradients too for a first-order S).
  /// `at_centre`: an enclosure of the same solution at the box centre (first-order boxes), which
  /// narrows the value by the slope form x(z) - x(c) = sum_k D(z)^-1 (b_k - D_k x(c)) (z_k - c_k).
  void solve(VecNT<S>& b, const VecNT<Interval>* at_centre = nullptr) const;
  std::vector<double> radius_;  // the box's half-widths about the centre (last evaluate(); empty: none)
  VecNT<Interval> load_box_plant();
  /// Delta(e')'s enclosure over the box and |e'_i| <= half_width[i] (coulomb_remainder).
  void coulomb_delta(const VecN& half_width, VecNT<Interval>& delta) const;
  int m_ = 0;  // gradient variables of the last evaluate()
};

extern template struct DisturbanceEnclosure<Interval>;
extern template struct DisturbanceEnclosure<FirstOrder<16>>;
extern template struct DisturbanceEnclosure<FirstOrder<24>>;
extern template struct DisturbanceEnclosure<FirstOrder<48>>;
extern template struct DisturbanceEnclosure<FirstOrder<56>>;
extern template struct DisturbanceEnclosure<SecondOrder<13>>;

}  // namespace cdcsynth
