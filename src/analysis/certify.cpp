// Best-first interval branch and bound for N (37), M (38), N_inf (57) and M_inf (58); see certify.hpp and
// docs/analysis.md, "Certified bounds". Built with -ffp-contract=off.
#include "cdcsynth/analysis/certify.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>
#include <numeric>
#include <queue>
#include <tuple>
#include <stdexcept>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/parallel.hpp"
#include "certify_eval.hpp"
#include "certify_norm.hpp"
#include "search_space.hpp"

namespace cdcsynth {

bool certifiable(BoundKind) { return true; }

namespace {
// The second-order form's variables: the box coordinates and e' (paper3dof's N: 10 + 3).
// MatNT of SecondOrder<13> (8 x 8 entries of 1680 bytes) stays under Eigen's 128 KiB check.
constexpr int kSecondOrderSize = 13;
constexpr double kSecondOrderRatio = 1.5;
// The same gate on arms whose box coordinates exceed one second-order form (the subset mode:
// puma560, the Panda). Measured with a temporary driver, split, 10 ms, one core (21 December
// 2026): the Panda's N at 10 000 boxes 87.7 % in 17.6 s with the gate at 1.5, 37.5 % in 95 s at 3,
// where 1.5 needs about 64 000 boxes for 71.9 %; its N_inf 87.9 % in 29 s -> 61.9 % in 51 s;
// puma560 at 20 000 boxes: N 4.41 % in 79 s -> 4.38 % in 89 s, N_inf 25.30 % in 57 s -> 25.08 %
// in 62 s. On paper3dof (one form over every coordinate) the same wider gate lost: the tight
// variant with payload 127 -> 117 % in 3.8 times the time, where more first-order boxes reach 36.5 %.
constexpr double kSecondOrderRatioSubset = 3.0;
// M, M_inf (CertifyOptions::second_order_matrix): the form runs on a box whose parent's bound
// exceeds the lower bound by at most this many times what the tolerance allows (the stopping
// level minus the lower bound). Measured on paper3dof (scripts/certify_table's cases, 40 000
// boxes, 21 December 2026): for M (below 1 its tolerance is on the margin 1 - M, so the allowed
// excess is small) 20 / 50 / 100 gave the tight variant without payload at 10 ms 37 369 / 20 417 /
// 16 035 boxes to converge (none at 40 000 without the form) and the split variant with payload
// 0.82 / 0.95 / 1.09 s for 10 and 50 ms together (0.91 s without); for M_inf (>= 1: 1 % of it) 5 / 10 / 20
// gave the tight variant with payload at 50 ms 2.01 % / converged in 39 093 / 39 131 boxes
// (2.57 % without) and the split variant with payload at 10 ms 1.9 / 2.1 / 2.5 s (0.85 s without).
constexpr double kMatrixGateM = 50;
constexpr double kMatrixGateMinf = 10;
// N_inf: the e' box is cut into kEdotCells^n cells for the quadratic part (bound(), up to 4
// joints). Measured on paper3dof (split, 0-0.5 kg, 10 / 50 ms): 2 cells per side converge in
// 16 817 / 8537 boxes, 4 in 15 159 / 7657 (20.5 / 11.1 s), 8 in 14 807 / 7449 at 1.5 times the time.
constexpr int kEdotCells = 4;
// N, N_inf: the branch and bound's root boxes cover the held-sample cells of about a span of
// t at once (run(), Solver::last_). The maximum is flat along the trajectory, so at 10 ms each of
// 201 cells grew its own tree to about the same bound (docs/analysis.md §4a, "Where a 10 ms
// bound's boxes go"). Measured on paper3dof at 40 000 boxes (21 December 2026), cells per root
// 1 / 5 / 8: tight N at 10 ms without payload 11.3 / 4.33 / 4.15 %, with payload 279 / 87.5 /
// 87.6 %; split N at 10 ms converged in 11 249 / 10 749 / 11 008 boxes. At 50 ms 2 and 8 cells
// lost (split N 5151 -> 5423 and 5500 boxes, tight with payload 67.1 -> 70.8 and 72.0 %), so the
// span is 50 ms (CertifyOptions::root_span): one cell per root from T_beta = 50 ms up. Only where
// one second-order form takes every box coordinate (paper3dof; not puma560 or the Panda, run()).
int window_cells(double tbeta, double span) {
  if (!(span > 0) || !(tbeta > 0)) return 1;
  return std::max(1, static_cast<int>(std::min(1e6, std::floor(span / tbeta + 1e-9))));
}
// N's vertex form: the box coordinates whose bilinear terms with e' and s are taken at the
// vertices (2^3 dual forms per box where it runs). Measured on paper3dof at 40 000 boxes
// (21 December 2026): tight without payload 3.68 -> 2.92 % (50 ms), 16.8 -> 15.5 % (10 ms) for
// 10-20 % more time; split at 10 ms converged in 12 273 boxes instead of 13 489 (payload) and in
// 20 279 instead of 25 571 (none). Tight, 50 ms, 20 000 boxes: 7.89 % without it; with 2, 3, 4
// and 6 coordinates 6.76, 6.53, 6.41 and 6.20 %, at 1.12, 1.23, 1.32 and 1.89 times the time.
constexpr int kVertexCoordinates = 3;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

namespace {

inline void restrict_to(Interval& x, double lo, double hi) { x = intersect(x, Interval(lo, hi)); }
template <class Form>  // FirstOrder<K>, SecondOrder<K>: the value only
void restrict_to(Form& x, double lo, double hi) { x.v = intersect(x.v, Interval(lo, hi)); }

template <int K>
class Solver {
 public:
  using F = FirstOrder<K>;
  Solver(const BoundTask& task, const CertifyOptions& options)
      : pr_(*task.problem), space_(*task.problem, task.neighbourhood, task.gamma, task.kind),
        opt_(options), fo_(pr_), fc_(pr_), iv_(pr_), ivp_(pr_), ev_(pr_), m_(space_.free()) {
    torus_ = space_.e_torus && !space_.needs_n;
    for (int j = 0; j < m_; ++j)
      if (pr_.layout().at(space_.full_index[j]).group == SearchLayout::Group::Time) t_z_ = j;
    is_s_.assign(m_, 0);
    in_ball_.assign(m_, 0);
    for (const auto& ball : space_.balls)
      for (int j : ball) in_ball_[j] = 1;
    if (space_.needs_n) {
      const SearchLayout layout = pr_.layout();
      for (int j = 0; j < m_; ++j) {
        const SearchLayout::Group g = layout.at(space_.full_index[j]).group;
        if (g == SearchLayout::Group::S) s_index_.push_back(j);
        if (g == SearchLayout::Group::Edot) edot_index_.push_back(j);
      }
      analytic_.assign(m_, 0);
      for (int j : s_index_) analytic_[j] = 1, is_s_[j] = 1;
      for (int j : edot_index_) analytic_[j] = 1;
      for (int j = 0; j < m_; ++j)
        if (!is_s_[j]) so_index_.push_back(j);  // the box coordinates and e' 
      // More than kSecondOrderSize (puma560: 23 box coordinates and 6 of e'): the form runs over
      // the kSecondOrderSize box coordinates of each box with the largest remainder shares, on the
      // face where the others sit at the centre (second_order_gradients).
      subset_ = static_cast<int>(so_index_.size()) > kSecondOrderSize;
      if (options.second_order && (!subset_ || options.second_order_subset)) {
        so_ = std::make_unique<DisturbanceEnclosure<SecondOrder<kSecondOrderSize>>>(pr_);
        so_z_.resize(m_), so_x_.resize(pr_.layout().size());
      }
      // Coulomb friction: n is enclosed with its velocity held at q'_d, plus its remainder
      // (DisturbanceEnclosure::coulomb_split), so that the structure of (34) used below holds.
      for (int i = 0; i < pr_.n; ++i) coulomb_ = coulomb_ || (pr_.model.drive_train && pr_.model.coulomb[i] != 0);
      fo_.coulomb_split = fc_.coulomb_split = iv_.coulomb_split = coulomb_;
      if (so_) so_->coulomb_split = coulomb_;
    } else if (!torus_) {
      // M, M_inf: the same form over every box coordinate (t, e, parameter errors, payload: no
      // e', s), where they are at most kSecondOrderSize; the long chains stay first-order.
      analytic_.assign(m_, 0);
      for (int j = 0; j < m_; ++j) so_index_.push_back(j);
      subset_ = m_ > kSecondOrderSize;
      if (options.second_order && options.second_order_matrix && !subset_) {
        so_ = std::make_unique<DisturbanceEnclosure<SecondOrder<kSecondOrderSize>>>(pr_);
        so_z_.resize(m_), so_x_.resize(pr_.layout().size());
      }
    }
  }

  CertifiedBound run(double lower);
  /// certify_box_upper: the bound of one box (tightened onto the balls first), with `lower` as the
  /// lower bound so far; infinity where the box misses the set or D is not proven.
  double box_upper(int cell, std::vector<double> lo, std::vector<double> hi, double lower, double parent,
                   int last = -1) {
    best_lower_ = lower;
    cell_lower_.assign(pr_.samples(), 0.0);
    if (!tighten(lo.data(), hi.data())) return std::numeric_limits<double>::infinity();
    last_ = last;
    const double upper = bound(cell, lo.data(), hi.data(), parent).upper;  // not capped by `parent`: the box's own
    last_ = -1;
    return upper;
  }
  BoxCoefficients box_coefficients(int cell, std::vector<double> lo, std::vector<double> hi, double lower,
                                   double parent) {
    record_ = std::make_unique<BoxCoefficients>();
    box_upper(cell, std::move(lo), std::move(hi), lower, parent);
    BoxCoefficients out = std::move(*record_);
    record_.reset();
    return out;
  }
  /// The paper variant's M and M_inf (torus_): one tree over the configurations for every held
  /// sample at once (run() would cover the torus once per cell).
  CertifiedBound run_torus(double lower);
  bool out_of_budget(const CertifiedBound& out, std::chrono::steady_clock::time_point start) const {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out.boxes >= opt_.max_boxes || seconds >= opt_.max_seconds;
  }
  /// The result's cells, reason (`where` D failed: the rest of the sentence), lower point and time.
  void finish(CertifiedBound& out, const std::vector<double>& cell_upper,
              std::chrono::steady_clock::time_point start, const std::string& where) const;

 private:
  struct Bounded {
    double upper;
    int split;       // coordinate to bisect, -1 when the bound is exact on the box
    // +1 / -1 where the bound's function is proven increasing / decreasing in z_k on the
    // whole box (a coordinate in no ball): its maximum is then on that face, and the box is
    // collapsed onto it (the classic monotonicity test of interval branch and bound). Set for
    // M only (matrix_norm_monotone).
    signed char dir[K] = {};
  };
  // The cell of held sample k: t in [k T_beta, (k+1) T_beta], cut at the trajectory's end
  // (the span CellObjective gives the local search).
  double t_lo(int cell) const { return pr_.sample_time(cell); }
  double t_hi(int cell) const { return std::max(t_lo(cell), std::min(pr_.sample_time(cell + 1), pr_.duration)); }

  /// z (normalised, SearchSpace's layout) -> x (full layout), as enclosures: the map of
  /// SearchSpace::to_full, with t restricted to the cell.
  template <class S>
  void to_full(const S* z, int cell, S* x) const {
    using G = SearchLayout::Group;
    const SearchLayout layout = pr_.layout();
    const UncertaintySet& u = pr_.uncertainty;
    for (int f = 0; f < layout.size(); ++f) x[f] = S(0.0);
    if (!(u.payload_max > u.payload_min)) x[layout.payload()] = S(u.payload_min);
    for (int j = 0; j < m_; ++j) {
      const int f = space_.full_index[j];
      const SearchLayout::Slot slot = layout.at(f);
      switch (slot.group) {
        case G::Time: {
          // torus_: every cell's boxes are of q = q_d(t) + e at cell 0's t (see run_torus)
          // last_ > cell: a box over cells cell..last_ (run()), t over their union
          const int tc = torus_ ? 0 : cell, tl = torus_ ? 0 : last_cell(cell);
          x[f] = S(t_lo(tc)) + z[j] * (S(t_hi(tl)) - S(t_lo(tc)));
          restrict_to(x[f], t_lo(tc), t_hi(tl));  // the exact t lies in the cell (or the cells)
          break;
        }
        case G::E: x[f] = S(space_.scale_e[slot.k]) * z[j]; break;
        case G::Edot: x[f] = S(space_.scale_edot[slot.k]) * z[j]; break;
        case G::S: x[f] = S(space_.gamma) * z[j]; break;
        case G::Relative: x[f] = S(u.parameters[slot.k].bound) * z[j]; break;
        case G::Payload: x[f] = S(u.payload_min) + z[j] * (S(u.payload_max) - S(u.payload_min)); break;
      }
    }
  }

  /// Shrinks the box to the bounding box of its intersection with the balls; false when
  /// the box misses a ball (it then holds no point of the set).
  bool tighten(double* lo, double* hi) const {
    for (const auto& ball : space_.balls) {
      double minsq[4 * kMaxDof];
      Interval total(0.0);
      for (size_t a = 0; a < ball.size(); ++a) {
        const int j = ball[a];
        const Interval g(Interval(lo[j], hi[j]).mig());
        minsq[a] = (g * g).lo;
        total += Interval(minsq[a]);
      }
      if (total.lo > 1.0) return false;
      for (size_t a = 0; a < ball.size(); ++a) {
        Interval others(0.0);
        for (size_t b = 0; b < ball.size(); ++b)
          if (b != a) others += Interval(minsq[b]);
        const double room = (Interval(1.0) - Interval(others.lo)).hi;
        const double r = room <= 0 ? 0.0 : sqrt(Interval(room)).hi;
        const int j = ball[a];
        lo[j] = std::max(lo[j], -r), hi[j] = std::min(hi[j], r);
        if (lo[j] > hi[j]) return false;
      }
    }
    return true;
  }

  /// `parent`: the upper bound of the box this one was split from (infinity for a root box).
  Bounded bound(int cell, const double* lo, const double* hi, double parent);
  void second_order_gradients(int cell, const double* lo, const double* hi, const double* c, const double* r);
  void matrix_gradients(int ms, const double* rs, const int* a_of);
  void record_coefficients(const double* lo, const double* hi, const double* c, const double* r);
  void try_lower(int cell, const double* z);
  /// A box (or the run) settles when its upper bound is at most this: (1 + tol) times the lower
  /// bound, and for M and M_inf below 1 also 1 - (1 - lower)/(1 + tol), i.e. the tolerance on the
  /// margin 1 - M, which Corollaries 1-2 divide by (their k_o threshold is proportional to
  /// 1/(1 - M); with M near 1 a 1 % tolerance on M moved it by 70 %, docs/analysis.md §4a).
  double settle_level() const {
    const double level = (1 + opt_.tol) * best_lower_;
    if (space_.needs_n || !(best_lower_ < 1)) return level;
    return std::min(level, 1 - (1 - best_lower_) / (1 + opt_.tol));
  }
  /// Coulomb friction's part of n over the box and |e'_i| <= W_i.hi: D^-1 Delta(e') lies in
  /// shift + sum_j t_j (col_mid_j +- the column's radius), |t_j| <= 1; col_rad_i sums row i's
  /// column radii (rounded up). False when the box's solve is not available.
  bool coulomb_parts(const VecNT<Interval>& W, VecNT<Interval>& shift, MatN& col_mid, VecN& col_rad) const;

  const DisturbanceProblem& pr_;
  SearchSpace space_;
  CertifyOptions opt_;
  DisturbanceEnclosure<F> fo_;
  DisturbanceEnclosure<F> fc_;  // the first-order form at the box centre (second_order_gradients)
  // N, N_inf with at most kSecondOrderSize box coordinates and e' (so_index_: their z indices,
  // the second-order form's variables in that order; s enters it as its value, 0).
  std::unique_ptr<DisturbanceEnclosure<SecondOrder<kSecondOrderSize>>> so_;
  std::vector<int> so_index_;
  // run(): the box being bounded covers held samples cell..last_ (-1: one cell), its t over
  // their cells' union and the held values as their hulls (DisturbanceEnclosure::held_last).
  int last_ = -1;
  int last_cell(int cell) const { return !torus_ && last_ > cell ? last_ : cell; }
  int t_z_ = -1;  // t's z index
  // so_index_ is chosen per box among the box coordinates (too many for one form), and so_ runs
  // on the face where the others are at the centre (second_order_gradients).
  bool subset_ = false;
  std::vector<std::pair<double, int>> share_;  // (remainder share, z index) of the box coordinates
  std::unique_ptr<BoxCoefficients> record_;   // certify_box_coefficients: filled by second_order_gradients
  // second_order_gradients' z and full-layout variables (1.7 KB each: kept, not rebuilt per box)
  std::vector<SecondOrder<kSecondOrderSize>> so_z_, so_x_;
  // Set by second_order_gradients on the box being bounded: n's Hessian entries in (e'_a, z_l),
  // edot_h_[(i * m_ + k) * m_ + l] for row i, e' at z index k and box coordinate l (N_inf's
  // exact sign form uses them; fc_ holds the gradients at the centre).
  bool so_ok_ = false;
  std::vector<Interval> edot_h_;
  // M, M_inf, set by second_order_gradients (gbox_ok_): dD's gradient enclosures over the whole
  // box, gbox_[(i * n + j) * m_ + k] (matrix_gradients); fo_.dD's gradients then hold the path's
  // narrower coefficients, valid for the forms centred at the box centre only.
  bool gbox_ok_ = false;
  std::vector<Interval> gbox_;
  Interval& gbox(int i, int j, int k) { return gbox_[(static_cast<size_t>(i) * pr_.n + j) * m_ + k]; }
  DisturbanceEnclosure<Interval> iv_;
  DisturbanceEnclosure<Interval> ivp_;  // M_inf: the value at a face point (iv_ stays at the centre)
  DisturbanceEvaluator ev_;
  // The paper variant's M, M_inf: e covers every configuration, so a box of (e, parameters,
  // payload) at cell 0's t is bounded for every held sample; with reuse_ set, bound() keeps the
  // last box's evaluation and only resamples dD (35) to the cell's D^_d.
  bool torus_ = false;
  bool reuse_ = false, reuse_centre_ok_ = false, reuse_box_ok_ = false;
  // With reuse_: bound every D^_d in this hull (several cells at once) instead of the cell's.
  const MatNT<Interval>* hull_ = nullptr;
  std::vector<VecN> torus_qd_;  // q_d at each cell's t_lo (try_lower's shift of e)
  int m_;
  // N, N_inf: the z indices of s and e', held at 0 in the boxes and handled exactly (n is
  // affine in s and quadratic in e' with a known quadratic part, see bound()).
  std::vector<int> s_index_, edot_index_;
  std::vector<char> analytic_;
  std::vector<char> is_s_;  // z index k is a coordinate of s (hot loops ask this per entry)
  std::vector<char> in_ball_;  // z index k is in a ball (its box faces are not the set's)
  double best_lower_ = 0;
  bool coulomb_ = false;  // N, N_inf on a robot with Coulomb friction (coulomb_split)
  std::vector<double> cell_lower_;  // per cell: the largest value attained there
  std::vector<double> best_x_;
  int best_sample_ = -1;
};

template <int K>
void Solver<K>::try_lower(int cell, const double* zc) {
  double z[4 * kMaxDof + kMaxParameters + 4], x[4 * kMaxDof + kMaxParameters + 4];
  std::copy(zc, zc + m_, z);
  if (!space_.feasible(z)) space_.project(z);
  const int last = last_cell(cell);
  space_.to_full(z, t_lo(cell), t_hi(last), x);
  // over several cells: the point's own (its t lies in that cell's span)
  if (last > cell) {
    const double t = x[pr_.layout().time()];
    while (cell < last && !(t <= t_hi(cell))) ++cell;
  }
  if (torus_) {
    // The box's q = q_d(t_0) + e (cell 0's t) is cell k's e' = q - q_d(t_k), taken into
    // [-pi, pi] (2 pi periodic dynamics): a point of cell k's set with the box point's value.
    const SearchLayout at = pr_.layout();
    for (int i = 0; i < pr_.n; ++i) {
      double e = x[at.e() + i] + torus_qd_[0][i] - torus_qd_[cell][i];
      e = std::remainder(e, 2 * kPi);
      x[at.e() + i] = std::min(kPi, std::max(-kPi, e));
    }
  }
  const double v = space_.value(ev_.evaluate(x, cell, space_.needs_n));
  cell_lower_[cell] = std::max(cell_lower_[cell], v);
  if (v > best_lower_) {
    best_lower_ = v;
    best_x_.assign(x, x + pr_.dimension());
    best_sample_ = cell;
  }
}

template <int K>
bool Solver<K>::coulomb_parts(const VecNT<Interval>& W, VecNT<Interval>& shift, MatN& col_mid, VecN& col_rad) const {
  const int n = pr_.n;
  VecN hw(n);
  for (int a = 0; a < n; ++a) hw[a] = W[a].hi;
  MatNT<Interval> cols;
  if (!fo_.coulomb_columns(hw, shift, cols)) return false;
  col_mid.resize(n, n), col_rad.resize(n);
  for (int i = 0; i < n; ++i) {
    Interval acc(0.0);
    for (int j = 0; j < n; ++j) {
      col_mid(i, j) = cols(i, j).mid();
      acc += Interval(radius_about(cols(i, j), col_mid(i, j)));
    }
    col_rad[i] = acc.hi;
  }
  return true;
}

// N, N_inf: the gradient enclosures of n over the box narrowed by second-order information,
// where the first-order form's own enclosures keep a constant excess factor however small the
// box (docs/analysis.md §4a, "Second-order forms"). With H the Hessian enclosure over the box
// and g(c) the gradient at the centre c, moving the box coordinates from c to z one at a time
// in the path's order (below; l < k: l moves before k), the k-th step is
//   n(.., z_k, c_k+1, ..) - n(.., c_k, c_k+1, ..) = (g_k(c) + sum_{l<k} H_kl (z_l - c_l) + H_kk (z_k - c_k)/2) (z_k - c_k)
// (Taylor in z_k about the path's previous point, whose gradient is g_k(c) plus the mean value
// theorem along the earlier steps), so the mean-value form's coefficient of (z_k - c_k) lies in
// g_k(c) + sum_{l<k} |H_kl| r_l [-1, 1] + |H_kk| r_k / 2 [-1, 1], and in the first-order
// enclosure G_k as well (the mean value theorem on that step): their intersection replaces G_k.
// The coefficients of e' (held at 0 in the box: A(y), over the whole box) get
// g_a(c) + sum_l |H_al| r_l [-1, 1] (every path from c, e' itself not moving). s enters the
// second-order form as a constant: its coefficient -k_s gamma dD(y) is narrowed through dD.
template <int K>
void Solver<K>::second_order_gradients(int cell, const double* lo, const double* hi, const double* c,
                                       const double* r) {
  using SO = SecondOrder<kSecondOrderSize>;
  // The path's order among the box coordinates (below): by increasing first-order remainder
  // share sum_i rad G_ik r_k of n and of s's coefficient -k_s gamma dD, so that the coordinate
  // with the widest gradient enclosure moves last. Any order is sound (every function uses the
  // same path); measured on puma560 (split N, 10 ms, 10 000 boxes) this one gave 7.63 % against
  // 7.88 % in index order and 8.28 % in decreasing order.
  const double ksg = std::abs(pr_.ks) * space_.gamma;
  const double w_dD = space_.needs_n ? ksg : 1.0;  // M, M_inf: dD itself
  share_.clear();
  for (int k = 0; k < m_; ++k) {
    if (analytic_[k] || !(r[k] > 0)) continue;
    double sh = 0;
    for (int i = 0; i < pr_.n; ++i) {
      if (space_.needs_n) sh += 0.5 * fo_.n[i].g[k].width();
      for (int j = 0; j < pr_.n; ++j) sh += w_dD * 0.5 * fo_.dD(i, j).g[k].width();
    }
    share_.emplace_back(sh * r[k], k);
  }
  if (subset_) {
    // Too many coordinates for one form: it runs over the kSecondOrderSize box coordinates with
    // the largest shares, on the face of the box where the others are at the centre. The path
    // moves the chosen ones first, on that face, and then the others, whose coefficients stay the
    // first-order enclosures G_k over the box: so the chosen ones' coefficients need the Hessian
    // among them, and only on that face, where the centre's mean-value narrowing holds as well
    // (nothing else moves there). e' stays out (its coefficient A(y) would need the Hessian in
    // every box coordinate).
    const size_t keep = std::min<size_t>(share_.size(), kSecondOrderSize);
    std::partial_sort(share_.begin(), share_.begin() + keep, share_.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    share_.resize(keep);
    so_index_.clear();
    for (const auto& sk : share_) so_index_.push_back(sk.second);
    std::sort(so_index_.begin(), so_index_.end());
  }
  std::sort(share_.begin(), share_.end());
  const int ms = static_cast<int>(so_index_.size());
  double rs[kSecondOrderSize];
  for (int j = 0; j < m_; ++j) so_z_[j] = subset_ ? SO(Interval(c[j])) : SO(Interval(lo[j], hi[j]));
  for (int a = 0; a < ms; ++a) {
    const int j = so_index_[a];
    so_z_[j] = SO::variable(Interval(lo[j], hi[j]), a);
    rs[a] = r[j];
  }
  to_full(so_z_.data(), cell, so_x_.data());
  if (!so_->evaluate(so_x_.data(), cell, space_.needs_n, &iv_, rs, ms)) return;
  F zp[K], xp[4 * kMaxDof + kMaxParameters + 4];
  for (int j = 0; j < m_; ++j) zp[j] = F::variable(Interval(c[j]), j);
  to_full(zp, cell, xp);
  double zero[K] = {};
  if (!fc_.evaluate(xp, cell, space_.needs_n, &iv_, zero, m_)) return;
  // a_of[k]: the second-order variable of z index k (-1: s)
  int a_of[K];
  std::fill(a_of, a_of + m_, -1);
  for (int a = 0; a < ms; ++a) a_of[so_index_[a]] = a;
  int rank[kSecondOrderSize] = {};  // a variable's place on the path (box coordinates)
  for (size_t p = 0; p < share_.size(); ++p)
    if (a_of[share_[p].second] >= 0) rank[a_of[share_[p].second]] = static_cast<int>(p);
  auto narrow_gradients = [&](F& f, const SO& hess, const F& at_centre) {
    for (int k = 0; k < m_; ++k) {
      if (a_of[k] < 0) continue;  // s: not a second-order variable
      const int a = a_of[k];
      const bool box = !analytic_[k];  // a box coordinate (the path's order), or e' (every path)
      Interval rho(0.0);
      for (int b = 0; b < ms; ++b) {
        if (!(rs[b] > 0) || (box && rank[b] > rank[a])) continue;  // e' has rs 0: only box coordinates move
        const Interval hb = Interval(hess.h[SO::pair(b, a)].mag()) * Interval(rs[b]);
        rho += b == a ? hb * Interval(0.5) : hb;
      }
      const Interval both = intersect(f.g[k], at_centre.g[k] + Interval(-rho.hi, rho.hi));
      if (both.lo <= both.hi) f.g[k] = both;
    }
  };
  if (!space_.needs_n) {
    matrix_gradients(ms, rs, a_of);
    for (int i = 0; i < pr_.n; ++i)
      for (int j = 0; j < pr_.n; ++j) narrow_gradients(fo_.dD(i, j), so_->dD(i, j), fc_.dD(i, j));
    if (record_) record_coefficients(lo, hi, c, r);
    return;
  }
  // n, and dD: the coefficient of s is -k_s gamma dD(y), whose mean-value forms over the box
  // (N's second form, N_inf's structured s columns) use dD's gradients in the same way.
  edot_h_.assign(static_cast<size_t>(pr_.n) * m_ * m_, Interval(0.0));
  for (int i = 0; i < pr_.n; ++i)
    for (int k : edot_index_)
      for (int l = 0; l < m_; ++l)
        if (!analytic_[l] && a_of[l] >= 0 && a_of[k] >= 0)
          edot_h_[(static_cast<size_t>(i) * m_ + k) * m_ + l] = so_->n[i].h[SO::pair(a_of[l], a_of[k])];
  so_ok_ = !subset_;  // edot_h_ needs e' among the variables
  for (int i = 0; i < pr_.n; ++i) {
    narrow_gradients(fo_.n[i], so_->n[i], fc_.n[i]);
    for (int j = 0; j < pr_.n; ++j) narrow_gradients(fo_.dD(i, j), so_->dD(i, j), fc_.dD(i, j));
  }
  if (record_) record_coefficients(lo, hi, c, r);
}

// M, M_inf: the path's coefficients (narrow_gradients, after this) hold for the mean-value forms
// centred at c only. matrix_norm_monotone and M_inf's slope form need dD's gradient at every
// point z of the box, which is g(c) + sum_l H_kl(xi) (z_l - c_l) for a xi of the box (the mean
// value theorem on the gradient), so in g(c) + sum_l |H_kl| r_l [-1, 1] with every l and the
// whole r_k; intersected with the first-order enclosure G_k. Kept in gbox_.
template <int K>
void Solver<K>::matrix_gradients(int ms, const double* rs, const int* a_of) {
  using SO = SecondOrder<kSecondOrderSize>;
  const int n = pr_.n;
  gbox_.assign(static_cast<size_t>(n) * n * m_, Interval(0.0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < m_; ++k) {
        Interval g = fo_.dD(i, j).g[k];
        if (a_of[k] >= 0) {
          Interval rho(0.0);
          for (int b = 0; b < ms; ++b)
            if (rs[b] > 0) rho += Interval(so_->dD(i, j).h[SO::pair(b, a_of[k])].mag()) * Interval(rs[b]);
          const Interval both = intersect(g, fc_.dD(i, j).g[k] + Interval(-rho.hi, rho.hi));
          if (both.lo <= both.hi) g = both;
        }
        gbox(i, j, k) = g;
      }
  gbox_ok_ = true;
}

template <int K>
void Solver<K>::record_coefficients(const double* lo, const double* hi, const double* c, const double* r) {
  BoxCoefficients& rec = *record_;
  const int n = pr_.n;
  const bool matrix = !space_.needs_n;
  std::vector<char> on(m_, 0);
  rec.path.clear();
  for (const auto& sk : share_) rec.path.push_back(sk.second), on[sk.second] = 1;  // the narrowed ones
  for (int k = 0; k < m_; ++k)
    if (!analytic_[k] && r[k] > 0 && !on[k]) rec.path.push_back(k);  // then the others (subset mode)
  rec.centre.assign(c, c + m_), rec.box_lo.assign(lo, lo + m_), rec.box_hi.assign(hi, hi + m_);
  const int rows = matrix ? n * n : n;
  rec.lo.assign(rows, std::vector<double>(m_)), rec.hi.assign(rows, std::vector<double>(m_));
  if (matrix) rec.grad_lo = rec.lo, rec.grad_hi = rec.hi;
  for (int e = 0; e < rows; ++e)
    for (int k = 0; k < m_; ++k) {
      const Interval g = matrix ? fo_.dD(e / n, e % n).g[k] : fo_.n[e].g[k];
      rec.lo[e][k] = g.lo, rec.hi[e][k] = g.hi;
      if (matrix) {
        const Interval& gb = gbox(e / n, e % n, k);
        rec.grad_lo[e][k] = gb.lo, rec.grad_hi[e][k] = gb.hi;
      }
    }
}

template <int K>
typename Solver<K>::Bounded Solver<K>::bound(int cell, const double* lo, const double* hi, double parent) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int n = pr_.n;
  const bool window = last_cell(cell) > cell;
  {
    const int hl = window ? last_ : -1;
    iv_.held_last = fo_.held_last = fc_.held_last = ivp_.held_last = hl;
    if (so_) so_->held_last = hl;
  }
  F zf[K];
  double c[K], r[K];
  for (int j = 0; j < m_; ++j) {
    zf[j] = F::variable(Interval(lo[j], hi[j]), j);
    c[j] = std::min(hi[j], std::max(lo[j], 0.5 * lo[j] + 0.5 * hi[j]));
    r[j] = std::max((Interval(hi[j]) - Interval(c[j])).hi, (Interval(c[j]) - Interval(lo[j])).hi);
  }
  F x[4 * kMaxDof + kMaxParameters + 4];
  to_full(zf, cell, x);
  auto widest = [&] {
    int w = 0;
    for (int j = 1; j < m_; ++j)
      if (hi[j] - lo[j] > hi[w] - lo[w]) w = j;
    return w;
  };
  // The centre first: its enclosure narrows D and h of the box (mean-value form) before the
  // interval Cholesky, and serves the centred forms below.
  Interval zc[K], xc[4 * kMaxDof + kMaxParameters + 4];
  for (int j = 0; j < m_; ++j) zc[j] = Interval(c[j]);
  to_full(zc, cell, xc);
  bool centre_ok, box_ok;
  if (reuse_) {  // torus_: the same box as the last call, another held sample (or a hull of them)
    centre_ok = reuse_centre_ok_;
    box_ok = reuse_box_ok_;
    if (hull_) {
      if (centre_ok) iv_.resample(*hull_);
      if (box_ok) fo_.resample(*hull_, centre_ok ? &iv_ : nullptr);
    } else {
      if (centre_ok) iv_.resample(cell);
      if (box_ok) fo_.resample(cell, centre_ok ? &iv_ : nullptr);
    }
  } else {
    centre_ok = reuse_centre_ok_ = iv_.evaluate(xc, cell, space_.needs_n);
    box_ok = reuse_box_ok_ = fo_.evaluate(x, cell, space_.needs_n, centre_ok ? &iv_ : nullptr, r, m_);
  }
  if (!box_ok) {
    // D not proven positive definite on the box: split where D varies most. (Weighting the
    // variation by C ~ D^-1 was tried: on paper3dof's tight variant it left boxes unproven
    // within 15000 boxes, and on puma560 it gave N <= 3538 against 1250 at 10000 boxes.)
    int w = -1;
    double most = 0;
    for (int k = 0; k < m_; ++k) {
      double sm = 0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) sm += fo_.D(i, j).g[k].mag() * r[k];
      if (sm > most) most = sm, w = k;
    }
    return {kInf, w < 0 ? widest() : w};
  }

  // The second-order form costs about three times a first-order box; it is used where the parent's
  // bound is within kSecondOrderRatio of the lower bound, where the last percent is being
  // closed. Far above (paper3dof's tight variant with payload, 3.4 times the lower bound after
  // 40000 boxes) its gain was small (N 282 -> 238 %) for 2.3 times the time. On long chains
  // (subset mode) within kSecondOrderRatioSubset. The refined form of N and its boxed remainder
  // share the gate.
  so_ok_ = false;
  gbox_ok_ = false;
  const bool near_lower =
      space_.needs_n ? parent <= (subset_ ? kSecondOrderRatioSubset : kSecondOrderRatio) * best_lower_
                     : parent - best_lower_ <= (space_.kind == BoundKind::M ? kMatrixGateM : kMatrixGateMinf) *
                                                   (settle_level() - best_lower_);
  if (so_ && centre_ok && near_lower) second_order_gradients(cell, lo, hi, c, r);
  // Per-entry gradient magnitudes over the box, and the smear |G_k| r_k of each coordinate.
  double smear[K] = {};
  double cp[K];  // the point of the centred form (centre, or a face where monotone)
  std::copy(c, c + m_, cp);
  double upper = kInf;
  signed char dir[K] = {};
  if (space_.kind == BoundKind::N) {
    // For fixed y = (t, e, parameters, payload), n is exactly
    //   n(y, e', s) = n(y, 0, 0) + A(y) e' + B(y) s - D^-1 Gamma(q)[e', e']            (34)
    // (h(q, q'_d + e') = h(q, q'_d) + 2 Gamma[q'_d, e'] + Gamma[e', e'], B = -k_s dD), so e'
    // and s are held at 0 in the box and A, B are the gradient enclosures G_k over the box in
    // y. With the mean value theorem in y from the centre c (G_k = J_k +- rad G_k):
    //   n in a(c) + sum_y J_k (z_k - c_k) + sum_{e', s} J_k z_k + rho,
    //   |rho_i| <= rad a_i(c) + sum_y rad G_ik r_k + ||rad G_i,e'|| rho_e' + ||rad G_i,s|| + |q_i|
    // with q an enclosure of D^-1 Gamma[e', e'] over the box and the e'-ball's bounding box.
    // The linear part is maximised over the blocks (box coordinates, unsplit balls, the e'- and
    // s-balls) by the dual form (blocks_affine_upper).
    const bool have_quad = centre_ok;
    // The e'-ball's radius in z given the rest of its ball (tight: [e; e'] share one).
    std::vector<int> joint_e;
    for (const auto& ball : space_.balls)
      if (std::find(ball.begin(), ball.end(), edot_index_[0]) != ball.end())
        for (int j : ball)
          if (!analytic_[j]) joint_e.push_back(j);
    bool joint_whole = !joint_e.empty();
    Interval used_sq(0.0);
    for (int j : joint_e) {
      used_sq += sqr(Interval(Interval(lo[j], hi[j]).mig()));
      joint_whole = joint_whole && lo[j] == -1.0 && hi[j] == 1.0;
    }
    const double rho_e = used_sq.lo >= 1.0 ? 0.0 : std::min(1.0, sqrt(Interval(1.0) - Interval(used_sq.lo)).hi);
    // n x m: m (free coordinates, up to 56) exceeds MatN's kMaxDof columns, so dynamic.
    Eigen::MatrixXd Jc(n, m_), Rg(n, m_);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < m_; ++k) {
        const Interval& g = fo_.n[i].g[k];
        Jc(i, k) = g.mid();
        Rg(i, k) = radius_about(g, Jc(i, k));
        // Split where the remainder (not the linear part, which is exact) comes from.
        if (!analytic_[k]) smear[k] += (Interval(Rg(i, k)) * Interval(r[k])).hi;
      }
    VecNT<Interval> W(n), quad(n);
    for (int a = 0; a < n; ++a) {
      const double w = (Interval(rho_e) * Interval(space_.scale_edot[a])).hi;
      W[a] = Interval(-w, w);
    }
    // Coulomb friction: the true n is n_c - D^-1 Delta(e'), n_c held at q'_d (the structure
    // below), with D^-1 Delta(e') in cshift + sum_j t_j ccols_j, |t_j| <= 1, over the box and
    // the e'-ball's bounding box: cshift's midpoint moves into the centre, the columns' midpoints
    // become n one-column blocks of the dual form, and every radius goes to the remainder cq.
    VecNT<Interval> cshift = VecNT<Interval>::Constant(n, Interval(0.0));
    MatN ccol_mid = MatN::Zero(n, 0);
    VecN cq = VecN::Zero(n);
    const bool cq_ok = !(coulomb_ && have_quad) || coulomb_parts(W, cshift, ccol_mid, cq);
    if (have_quad && cq_ok && fo_.quadratic_velocity(W, quad)) {
      VecNT<Interval> ball(n);
      if (fo_.quadratic_velocity_ball(space_.scale_edot, rho_e, ball))
        for (int i = 0; i < n; ++i) quad[i] = intersect(quad[i], ball[i]);
      // The quadratic part -D^-1 Gamma[e', e'] lies in -quad, which need not be centred at 0
      // (over the ball its range is radius^2 [min(0, lambda_min N_i), max(0, lambda_max N_i)]):
      // its midpoint can move into the centre a0, leaving only its radius in the remainder.
      // Both are sound; the shift is taken when it shrinks ||a0|| + ||quadratic part|| (it can
      // also push a0 outward: paper3dof without payload, N 1.35 -> 1.55 % at 10 ms if always).
      VecN a0(n), ra(n), quad_rad(n);
      VecNT<Interval> centre_n(n);
      double shifted = 0, plain = 0, shifted_q = 0, plain_q = 0;
      for (int i = 0; i < n; ++i) {
        const double qc = quad[i].mid(), c0 = iv_.n[i].mid();
        shifted += (c0 - qc) * (c0 - qc), plain += c0 * c0;
        shifted_q += sqr(Interval(radius_about(quad[i], qc))).hi, plain_q += sqr(Interval(quad[i].mag())).hi;
      }
      const bool shift = std::sqrt(shifted) + std::sqrt(shifted_q) < std::sqrt(plain) + std::sqrt(plain_q);
      for (int i = 0; i < n; ++i) {
        const double qc = shift ? quad[i].mid() : 0.0;
        quad_rad[i] = radius_about(quad[i], qc);
        centre_n[i] = iv_.n[i] - Interval(qc) - cshift[i];
        a0[i] = centre_n[i].mid();
      }
      // ra_rest: the remainder without the centre's own rounding (the joint form moves the centre)
      VecN ra_rest(n);
      for (int i = 0; i < n; ++i) {
        Interval acc(0.0);
        Interval re(0.0), rs(0.0), rj(0.0);
        for (int k = 0; k < m_; ++k) {
          const bool in_joint = joint_whole && std::find(joint_e.begin(), joint_e.end(), k) != joint_e.end();
          if (in_joint || (joint_whole && analytic_[k] && std::find(edot_index_.begin(), edot_index_.end(), k) != edot_index_.end()))
            rj += sqr(Interval(Rg(i, k)));
          else if (!analytic_[k]) acc += Interval(Rg(i, k)) * Interval(r[k]);
          else if (is_s_[k]) rs += sqr(Interval(Rg(i, k)));
          else re += sqr(Interval(Rg(i, k)));
        }
        acc += sqrt(rs) + sqrt(re) * Interval(rho_e) + sqrt(rj) + Interval(quad_rad[i]) + Interval(cq[i]);
        ra_rest[i] = acc.hi;
      }
      // Blocks of the linear part; `cols` maps block columns back to z indices, `width` is
      // the factor from a block's unit ball to z_k - base_k (base: c_k, or 0 in the joint form).
      // The joint form (the tight variant with e split): the box's e and e' as one block, the
      // unit ball [z_e; z_e'] of the set itself, with the centre moved to z_e = 0
      // (a0 - sum_e J_k c_k): the set {z_e in the box, |[z_e; z_e']| <= 1} lies in that ball, and
      // the e columns' coupling with e''s radius sqrt(1 - |z_e|^2), which the box form takes at
      // its largest over the box whatever e's columns choose, is then exact in the linear part.
      // The remainder is the box form's (it holds over the box and e''s radius rho_e).
      std::vector<int> starts, cols;
      std::vector<double> width, base;
      std::vector<char> used;
      Eigen::MatrixXd J(n, m_ + n);
      int w = 0, wz = 0;
      VecN jround(n), crad(n);
      Eigen::VectorXd wmax;
      auto plain_form = [&](bool joint) {
        starts.assign(1, 0), cols.clear(), width.clear(), base.clear(), used.assign(m_, 0);
        w = 0;
        auto add = [&](int k, double f, double b) {
          J.col(w++) = Jc.col(k) * f, cols.push_back(k), width.push_back(f), base.push_back(b), used[k] = 1;
        };
        if (joint_whole || joint) {
          for (int k : joint_e) add(k, 1.0, 0.0);
          for (int k : edot_index_) add(k, 1.0, 0.0);
          starts.push_back(w);
        } else if (rho_e > 0) {
          for (int k : edot_index_) add(k, rho_e, 0.0);
          starts.push_back(w);
        }
        for (int k : edot_index_) used[k] = 1;
        for (int k : s_index_) add(k, 1.0, 0.0);
        starts.push_back(w);
        for (const auto& ball : space_.balls) {  // an unsplit ball of box coordinates (split: e)
          bool whole = true;
          for (int j : ball) whole = whole && !used[j] && !analytic_[j] && lo[j] == -1.0 && hi[j] == 1.0;
          if (!whole) continue;
          for (int j : ball) add(j, 1.0, c[j]);
          starts.push_back(w);
        }
        for (int k = 0; k < m_; ++k)
          if (!used[k] && r[k] > 0) add(k, r[k], c[k]), starts.push_back(w);
        // Coulomb friction's columns, after every z column (wmax.head(w) maps back to z)
        wz = w;
        for (int i = 0; i < n; ++i) {
          Interval a = centre_n[i];
          if (joint)
            for (int k : joint_e) a -= Interval(Jc(i, k)) * Interval(c[k]);
          a0[i] = a.mid();
          crad[i] = radius_about(a, a0[i]);
        }
        // J's columns were formed in double (Jc times the block's factor): each entry is within
        // 2^-53 of its own magnitude of the exact product, and every w of a block's unit ball has
        // |w_col| <= 1, so row i of the linear part is within jround_i of the exact one; it joins
        // the remainder (of this form, and of the refined form, which reuses these columns).
        for (int i = 0; i < n; ++i) {
          Interval acc(0.0);
          for (int col = 0; col < wz; ++col) acc += Interval(std::fabs(J(i, col)));
          jround[i] = (acc * Interval(0x1p-52)).hi;
          ra[i] = (Interval(ra_rest[i]) + Interval(crad[i]) + Interval(jround[i])).hi;
        }
        for (int j = 0; j < ccol_mid.cols(); ++j) J.col(w++) = ccol_mid.col(j), starts.push_back(w);
        const double core = blocks_affine_upper(a0, J.leftCols(w), starts, wmax);
        Interval nr(0.0);
        for (int i = 0; i < n; ++i) nr += sqr(Interval(ra[i]));
        double up = (Interval(core) + sqrt(nr)).hi;
        // Near the lower bound, the remainder also as the box it is (|rho_i| <= ra_i: n one-column
        // blocks of the dual form) instead of its 2-norm added to the core: the core's maximising
        // direction rarely meets every row's remainder at once.
        if (near_lower) {
          Eigen::VectorXd wbox;
          const double boxed = blocks_affine_box_upper(a0, J.leftCols(w), starts, ra, wbox);
          if (boxed < up) up = boxed, wmax = wbox;
        }
        return up;
      };
      upper = plain_form(false);
      if (!joint_whole && !joint_e.empty() && rho_e > 0 && !(upper <= settle_level())) {
        // the box form's columns and centre, which the forms below build on if it stays smaller
        auto box_form = std::make_tuple(starts, cols, width, base, J, w, wz, jround, ra, a0, crad, wmax);
        const double uj = plain_form(true);
        if (uj < upper) upper = uj;
        else std::tie(starts, cols, width, base, J, w, wz, jround, ra, a0, crad, wmax) = std::move(box_form);
      }
      // The e' and s parts by the structure of (34). n is affine in s with coefficient exactly
      // B(y) = -k_s gamma dD(y) (z units), and its part linear in e' has the coefficient
      // A(y) = -dD K_v S - D^-1 dh/dq' S (edot_coefficient). Each has its own mean-value form
      // over the box, e.g. dD(y) = A0 + sum_k J'_k (z_k - c_k) + rho' (G'_k = J'_k +- rad G'_k),
      // so B(y) s = -k_s gamma (A0 s + sum_k (z_k - c_k) J'_k s + rho' s): the first term is the
      // s-ball block, each bilinear term (z_k - c_k) s lies in r_k times the unit ball
      // (|z_k - c_k| <= r_k, ||s|| <= 1) and becomes a block of its own, and |(rho' s)_i| <=
      // ||rho'_i||_2; the same for e' with its ball's radius. The gradient enclosures of n in
      // e' and s used above are of A and B over the whole box, so their widths (first order in
      // the box) enter the remainder; here only rho', of second order, does.
      // A box the plain form already settles (upper <= (1 + tol) lower) needs no second form:
      // it is set aside either way, and edot_coefficient's 2n first-order bias torques are the
      // dearest part of an N box. Nor does a box whose parent is above the second-order gate
      // (1.5 times the lower bound; 3 on long chains): there the second form never came out
      // smaller (counted on paper3dof, 50 ms tight with and without payload and 10 ms split with
      // payload, 21 December 2026: 0 of 16 200 such boxes; below the gate it won on 3142 of 7843,
      // by 0.1-0.4 %).
      const bool refine = near_lower && !(upper <= settle_level());
      MatNT<Interval> Ac;
      MatNT<F> Ab;
      if (refine && !edot_index_.empty()) {
        iv_.edot_coefficient(space_.scale_edot, Ac);
        fo_.edot_coefficient(space_.scale_edot, Ab, &iv_);
      }
      if (refine) {
        const Interval ksg = Interval(pr_.ks) * Interval(space_.gamma);
        const SearchLayout layout = pr_.layout();
        auto joint_of = [&](int k) { return layout.at(space_.full_index[k]).k; };
        auto is_s = [&](int k) { return is_s_[k] != 0; };
        // The exact coefficient of analytic column k (e' or s of joint j) at the centre, and its
        // gradient on the box in box coordinate kk.
        auto centre_coef = [&](int k, int i) {
          return is_s(k) ? -(ksg * iv_.dD(i, joint_of(k))) : Ac(i, joint_of(k));
        };
        auto coef_grad = [&](int k, int i, int kk) {
          return is_s(k) ? -(ksg * fo_.dD(i, joint_of(k)).g[kk]) : Ab(i, joint_of(k)).g[kk];
        };
        // rho(i, k): the second-order remainder of column k's coefficient, row i.
        Eigen::MatrixXd rho = Eigen::MatrixXd::Zero(n, m_);
        for (int k = 0; k < m_; ++k) {
          if (!analytic_[k]) continue;
          for (int i = 0; i < n; ++i) {
            const Interval cc = centre_coef(k, i);
            Interval acc(radius_about(cc, cc.mid()));
            for (int kk = 0; kk < m_; ++kk)
              if (!analytic_[kk] && r[kk] > 0) {
                const Interval g = coef_grad(k, i, kk);
                acc += Interval(radius_about(g, g.mid())) * Interval(r[kk]);
              }
            rho(i, k) = acc.hi;
          }
        }
        VecN ra2(n);
        for (int i = 0; i < n; ++i) {
          Interval acc(crad[i]);
          Interval re(0.0), rj(0.0), rs(0.0);
          for (int k = 0; k < m_; ++k) {
            const bool in_joint = joint_whole && std::find(joint_e.begin(), joint_e.end(), k) != joint_e.end();
            if (in_joint) rj += sqr(Interval(Rg(i, k)));
            else if (!analytic_[k]) acc += Interval(Rg(i, k)) * Interval(r[k]);
            else if (is_s(k)) rs += sqr(Interval(rho(i, k)));
            else if (joint_whole) rj += sqr(Interval(rho(i, k)));
            else re += sqr(Interval(rho(i, k)));
          }
          acc += sqrt(rs) + sqrt(re) * Interval(rho_e) + sqrt(rj) + Interval(quad_rad[i]) + Interval(cq[i]);
          ra2[i] = (acc + Interval(jround[i])).hi;
        }
        // Blocks: the same as above with the analytic columns from the centre's coefficients,
        // then, per box coordinate, one block for its bilinear term with e' (radius rho_e) and
        // one with s. Rounding of the products goes to `slack`.
        const double edot_radius = joint_whole ? 1.0 : rho_e;
        // The blocks into Jm (block ends in st, rounding added to sl), returning the width used:
        // the z blocks with the analytic columns from the centre's coefficients, then per box
        // coordinate its bilinear blocks with e' (radius rho_e) and with s, then Coulomb
        // friction's columns. At a vertex (nv > 0; see the vertex form below) the coordinates
        // V[a] sit at sg[a] r: their one-column blocks and bilinear blocks are left out, their
        // bilinear terms added to the analytic columns' coefficients.
        auto build_blocks = [&](int nv, const double* sg, const std::vector<int>& V, const std::vector<char>* inV,
                                Eigen::MatrixXd& Jm, std::vector<int>& st, Interval& sl) {
          st.assign(1, 0);
          int wc = 0;
          for (size_t bb = 0; bb + 1 < starts.size() && starts[bb] < wz; ++bb) {
            if (inV && starts[bb + 1] - starts[bb] == 1 && (*inV)[cols[starts[bb]]]) continue;  // joined a3
            for (int col = starts[bb]; col < starts[bb + 1]; ++col) {
              const int k = cols[col];
              if (analytic_[k]) {
                for (int i = 0; i < n; ++i) {
                  Interval v = centre_coef(k, i);
                  for (int a = 0; a < nv; ++a)
                    v += Interval(sg[a]) * Interval(coef_grad(k, i, V[a]).mid()) * Interval(r[V[a]]);
                  v = v * Interval(width[col]);
                  Jm(i, wc) = v.mid();
                  sl += Interval(radius_about(v, v.mid()));
                }
              } else {
                Jm.col(wc) = J.col(col);
              }
              ++wc;
            }
            st.push_back(wc);
          }
          for (int kk = 0; kk < m_; ++kk) {
            if (analytic_[kk] || !(r[kk] > 0) || (inV && (*inV)[kk])) continue;
            for (int pass = 0; pass < 2; ++pass) {  // e', then s
              const double radius = pass == 0 ? edot_radius : 1.0;
              if (!(radius > 0)) continue;
              const int before = wc;
              for (int k = 0; k < m_; ++k) {
                if (!analytic_[k] || is_s(k) != (pass == 1)) continue;
                for (int i = 0; i < n; ++i) {
                  const Interval v = Interval(coef_grad(k, i, kk).mid()) * Interval(r[kk]) * Interval(radius);
                  Jm(i, wc) = v.mid();
                  sl += Interval(radius_about(v, v.mid()));
                }
                ++wc;
              }
              if (wc > before) st.push_back(wc);
            }
          }
          for (int j = 0; j < ccol_mid.cols(); ++j) Jm.col(wc++) = ccol_mid.col(j), st.push_back(wc);
          return wc;
        };
        Eigen::MatrixXd J2(n, w + 2 * n * m_ + n);
        std::vector<int> starts2;
        Interval slack(0.0);
        const int w2 = build_blocks(0, nullptr, {}, nullptr, J2, starts2, slack);
        Eigen::VectorXd wmax2;
        const double core2 = blocks_affine_upper(a0, J2.leftCols(w2), starts2, wmax2);
        Interval nr2(0.0);
        for (int i = 0; i < n; ++i) nr2 += sqr(Interval(ra2[i]));
        double upper2 = (Interval(core2) + sqrt(nr2) + slack).hi;
        if (near_lower) {
          Eigen::VectorXd wbox;
          const double boxed = (Interval(blocks_affine_box_upper(a0, J2.leftCols(w2), starts2, ra2, wbox)) + slack).hi;
          if (boxed < upper2) upper2 = boxed, wmax2 = wbox;
        }
        if (upper2 < upper) {
          upper = upper2;
          wmax = wmax2.head(wz);
        }
        // The vertex form: the bilinear blocks take a fresh unit vector each, so the s (and e')
        // they multiply is not the s-ball block's own. With t_k = z_k - c_k, n is
        //   a0 + sum_k t_k J_k + (A(c) + sum_k t_k A'_k) e' + (B(c) + sum_k t_k B'_k) s + rho,
        // and for a subset V of the box coordinates, max over everything else of ||n - rho|| is
        // convex in t_V (a maximum of norms of affine functions of it), so its maximum over the
        // box is at a vertex of t_V: per vertex sigma, t_V's terms join a0 and the e' and s
        // blocks' matrices exactly, and the rest are blocks as above. V: the coordinates with the
        // largest bilinear blocks (up to kVertexCoordinates, each with its own one-column block).
        if (!joint_whole && !(upper <= settle_level())) {
          std::vector<std::pair<double, int>> cand;
          for (size_t bb = 0; bb + 1 < starts.size() && starts[bb] < wz; ++bb) {
            if (starts[bb + 1] - starts[bb] != 1) continue;
            const int k = cols[starts[bb]];
            if (analytic_[k] || !(r[k] > 0)) continue;
            double score = 0;
            for (int ka = 0; ka < m_; ++ka) {
              if (!analytic_[ka]) continue;
              const double radius = is_s(ka) ? 1.0 : rho_e;
              for (int i = 0; i < n; ++i) score += std::fabs(coef_grad(ka, i, k).mid()) * r[k] * radius;
            }
            if (score > 0) cand.push_back({score, k});
          }
          std::sort(cand.begin(), cand.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
          const int nv = std::min<int>(kVertexCoordinates, static_cast<int>(cand.size()));
          std::vector<int> V;
          std::vector<char> inV(m_, 0);
          for (int a = 0; a < nv; ++a) V.push_back(cand[a].second), inV[cand[a].second] = 1;
          double worst = -kInf;
          Eigen::MatrixXd J3(n, w + 2 * n * m_ + n);
          std::vector<int> starts3;
          for (int sp = 0; nv > 0 && sp < (1 << nv); ++sp) {
            double sg[kVertexCoordinates];
            for (int a = 0; a < nv; ++a) sg[a] = (sp >> a) & 1 ? 1.0 : -1.0;
            Interval slack3 = slack;  // the rounding of J2's columns kept below (a superset)
            Eigen::VectorXd a3(n);
            for (int i = 0; i < n; ++i) {
              Interval acc(a0[i]);
              for (int a = 0; a < nv; ++a) acc += Interval(sg[a]) * Interval(Jc(i, V[a])) * Interval(r[V[a]]);
              a3[i] = acc.mid();
              slack3 += Interval(radius_about(acc, a3[i]));
            }
            const int w3 = build_blocks(nv, sg, V, &inV, J3, starts3, slack3);
            Eigen::VectorXd wv;
            double u3 = (Interval(blocks_affine_upper(a3, J3.leftCols(w3), starts3, wv)) + sqrt(nr2) + slack3).hi;
            const double boxed3 = (Interval(blocks_affine_box_upper(a3, J3.leftCols(w3), starts3, ra2, wv)) + slack3).hi;
            u3 = std::min(u3, boxed3);
            worst = std::max(worst, u3);
            if (!(worst < upper)) break;  // no gain on this box
          }
          if (nv > 0 && worst < upper) upper = worst;
        }
      }
      // The lower-bound point: the maximiser of the linear model.
      for (size_t a = 0; a < cols.size(); ++a) cp[cols[a]] = base[a] + width[a] * wmax[a];
    }
  } else if (space_.kind == BoundKind::M) {
    // ||A(z)|| <= ||A(c)|| + || sum_k |G_k| r_k ||  (mean value theorem, entrywise)
    MatN R = MatN::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Interval acc(0.0);
        for (int k = 0; k < m_; ++k) {
          const Interval t = Interval(fo_.dD(i, j).g[k].mag()) * Interval(r[k]);
          acc += t;
          smear[k] += t.hi;
        }
        R(i, j) = acc.hi;
      }
    if (centre_ok) {
      MatNT<Interval> centred(n, n), narrowed(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const Interval a = iv_.dD(i, j);
          centred(i, j) = Interval((a - Interval(R(i, j))).lo, (a + Interval(R(i, j))).hi);
          narrowed(i, j) = intersect(centred(i, j), fo_.dD(i, j).v);
        }
      upper = std::min(spectral_upper(centred), spectral_upper(narrowed));
      // First-order exact: dD(z) = A0 + sum_k J_k (z_k - c_k) + rho, |rho_ij| <= rad dD_ij(c) +
      // sum_k rad G_ij,k r_k (the mean value theorem with G_k = J_k +- rad G_k), and the
      // affine part maximised over the box by the dilation bound (matrix_affine_upper); its
      // first term also over each ball of the set (e's), where the box's corner is outside it.
      MatN A0(n, n), Rm(n, n);
      std::vector<MatN> Jk(m_, MatN(n, n)), RGk(m_, MatN(n, n));
      double rsmear[K] = {};
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) A0(i, j) = iv_.dD(i, j).mid();
      // J_k = mid G_k, RG_k = rad G_k and the remainder R = rad dD(c) + sum_k RG_k r_k, for the
      // gradient enclosures G(i, j, k) given (adding each term to rsmear when `tally`)
      auto affine_parts = [&](auto G, MatN& R, bool tally) {
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            Interval acc(radius_about(iv_.dD(i, j), A0(i, j)));
            for (int k = 0; k < m_; ++k) {
              const Interval g = G(i, j, k);
              Jk[k](i, j) = g.mid();
              RGk[k](i, j) = radius_about(g, Jk[k](i, j));
              const Interval t = Interval(RGk[k](i, j)) * Interval(r[k]);
              acc += t;
              if (tally) rsmear[k] += t.hi;
            }
            R(i, j) = acc.hi;
          }
      };
      affine_parts([&](int i, int j, int k) -> Interval { return fo_.dD(i, j).g[k]; }, Rm, true);
      double sign[K], gsmear[K];
      const double dil = (Interval(matrix_affine_upper(A0, Jk, r, sign, gsmear, &space_.balls, c)) + Interval(spectral_upper(Rm))).hi;
      if (dil < upper) {
        upper = dil;
        for (int k = 0; k < m_; ++k) {
          smear[k] = rsmear[k] + gsmear[k];
          cp[k] = std::min(hi[k], std::max(lo[k], c[k] + sign[k] * r[k]));
        }
      }
      if (!torus_) {  // run_torus does not collapse boxes (a face of one cell is not of another)
        int mono[K];
        if (gbox_ok_) {  // the gradient at every point of the box, not the path's coefficients
          affine_parts([&](int i, int j, int k) -> Interval { return gbox(i, j, k); }, Rm, false);
        }
        matrix_norm_monotone(A0, Jk, RGk, r, Rm, mono);
        for (int k = 0; k < m_; ++k) dir[k] = static_cast<signed char>(mono[k]);
      }
    }
    MatNT<Interval> natural(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) natural(i, j) = fo_.dD(i, j).v;
    upper = std::min(upper, spectral_upper(natural));
  } else {
    // M_inf, N_inf: f = sum |a_i| over the entries a of dD (58) or n (57), Lipschitz with
    // generalised gradient in sum_i sign(a_i) G_i; where that gradient has a fixed sign on
    // the box the maximum lies on a face, and the centred form is taken there.
    const bool vec = space_.kind == BoundKind::N_inf;
    const int entries = vec ? n : n * n;
    auto fo_entry = [&](int e) -> const F& { return vec ? fo_.n[e] : fo_.dD(e % n, e / n); };
    // Sign enumeration: sum_e |a_e| = max over signs u of sum_e u_e a_e, the sign fixed where
    // a_e's enclosure on the box excludes 0 and enumerated where it does not (at most 2^10
    // patterns). For each u the linear part of the mean-value form is maximised exactly
    // (sum_k |sum_e u_e J_ek| r_k); the rest is sum_e (rad a_e(c) + sum_k rad G_ek r_k).
    // N_inf: e' and s are held at 0 in the box (as for N): their columns enter with width 1
    // (the whole box [-1, 1]) and the quadratic part D^-1 Gamma[e', e'] as a remainder.
    double enum_upper = kInf;
    double enum_cp[K];
    double width[K];
    for (int k = 0; k < m_; ++k) width[k] = vec && analytic_[k] ? 1.0 : r[k];
    VecNT<Interval> quad(n);
    // Coulomb friction (N_inf): -D^-1 Delta(e') in -(cshift_mid + sum_j t_j ccol_mid_j) +- cq
    VecN cq = VecN::Zero(n), cshift_mid = VecN::Zero(n);
    MatN ccol_mid = MatN::Zero(n, 0);
    bool quad_ok = !vec;
    std::vector<MatNT<Interval>> qm;
    bool have_qm = false;
    if (vec && centre_ok) {
      VecNT<Interval> W(n);
      for (int a = 0; a < n; ++a) W[a] = Interval(-space_.scale_edot[a], space_.scale_edot[a]);
      quad_ok = fo_.quadratic_velocity(W, quad);
      if (quad_ok && coulomb_) {  // as for N; here the shift's radius joins the remainder too
        VecNT<Interval> cshift;
        quad_ok = coulomb_parts(W, cshift, ccol_mid, cq);
        if (quad_ok) {
          cshift_mid.resize(n);
          for (int i = 0; i < n; ++i) {
            cshift_mid[i] = cshift[i].mid();
            cq[i] = (Interval(cq[i]) + Interval(radius_about(cshift[i], cshift_mid[i]))).hi;
          }
        }
      }
      // The same quadratic as z^T N_i z (e' = S z, |z_j| <= 1), for the bound per sign pattern.
      have_qm = quad_ok && fo_.quadratic_velocity_matrices(space_.scale_edot, qm);
    }
    if (centre_ok && quad_ok) {
      std::vector<int> ambiguous;
      int edot_joint[kMaxDof];  // the joint of each e' column (qface's slopes)
      {
        const SearchLayout layout = pr_.layout();
        for (size_t a = 0; a < edot_index_.size() && a < static_cast<size_t>(kMaxDof); ++a)
          edot_joint[a] = layout.at(space_.full_index[edot_index_[a]]).k;
      }
      std::vector<double> u(entries), am(entries);
      Eigen::MatrixXd Je(entries, m_);
      Interval remainder(0.0);
      // N_inf, the s columns by the structure of (34) (see the N bound): the coefficient of s
      // is -k_s gamma dD(y) = -k_s gamma (A0 + sum_y J'_k (z_k - c_k) + rho'), so for a sign
      // pattern u, max over the s-box of u^T B s <= k_s gamma (sum_j |u^T A0_j| + sum_k r_k
      // sum_j |u^T J'_k,j| + sum_ij |rho'_ij|). `remainder2` is the remainder without the s
      // columns' gradient widths and with rho' instead; Js, Jb the columns.
      const bool structured = vec && !s_index_.empty();
      const Interval ksg = Interval(pr_.ks) * Interval(space_.gamma);
      Interval remainder2(0.0);
      Eigen::MatrixXd Js, Jb;
      std::vector<int> bil;  // box coordinates with a bilinear term
      if (structured) {
        const SearchLayout layout = pr_.layout();
        Js.resize(n, s_index_.size());
        for (size_t a = 0; a < s_index_.size(); ++a) {
          const int j = layout.at(space_.full_index[s_index_[a]]).k;
          for (int i = 0; i < n; ++i) {
            const Interval v = -(ksg * iv_.dD(i, j).mid());
            Js(i, a) = v.mid();
            remainder2 += Interval(radius_about(v, v.mid()));
          }
        }
        for (int k = 0; k < m_; ++k)
          if (!analytic_[k] && r[k] > 0) bil.push_back(k);
        Jb.resize(n, n * bil.size());
        for (size_t b = 0; b < bil.size(); ++b)
          for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
              const Interval v = -(ksg * Interval(fo_.dD(i, j).g[bil[b]].mid()) * Interval(r[bil[b]]));
              Jb(i, n * b + j) = v.mid();
              remainder2 += Interval(radius_about(v, v.mid()));
            }
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            Interval acc(radius_about(iv_.dD(i, j), iv_.dD(i, j).mid()));
            for (int k : bil) {
              const Interval& g = fo_.dD(i, j).g[k];
              acc += Interval(radius_about(g, g.mid())) * Interval(r[k]);
            }
            remainder2 += ksg * acc;
          }
      }
      // N_inf, exact in the signs of s and e' where the second-order form ran (n <= 4): with the
      // y coordinates' mean-value form, B(y) = B0 + sum_l (z_l - c_l) B'_l (s's coefficient, as
      // above) and A(y) = A0 + sum_l (z_l - c_l) H_l (e''s, A0 = g_e'(c) and H_l the Hessian
      // enclosure in (e', z_l) over the box), n's part linear in (y, e', s) is for a row pattern u
      //   u^T a(c) + sigma^T B0^T u + tau^T A0^T u + sum_l (z_l - c_l) u^T (J_l + B'_l sigma + H_l tau)
      // at the s-vertex sigma and e'-vertex tau (affine in s and in e', so their maximum over the
      // boxes is at a vertex; the quadratic part in e' is bounded apart, qpart). Over the box in
      // y the last sum is at most sum_l r_l |u^T (J_l + B'_l sigma + H_l tau)|: each vertex pair's
      // coefficients are added before the absolute value, where the forms above take
      // |u^T J_l| + sum_j |u^T B'_l,j| + (the e' widths), the triangle inequality. The mids go to
      // that maximum, every radius to rem3.
      const int ne = static_cast<int>(edot_index_.size()), ns = static_cast<int>(s_index_.size());
      const bool exact = structured && so_ok_ && n <= 4 && ne == n && ns == n;
      Interval rem3(0.0);
      std::vector<int> yl;  // the box coordinates with r > 0
      Eigen::MatrixXd Bm, Gm, Bl, Hl;  // Bm(i, j), Gm(i, a); Bl(i, j * L + b), Hl(i, a * L + b)
      if (exact) {
        const SearchLayout layout = pr_.layout();
        for (int k = 0; k < m_; ++k)
          if (!analytic_[k] && r[k] > 0) yl.push_back(k);
        const int L = static_cast<int>(yl.size());
        Bm.resize(n, ns), Gm.resize(n, ne), Bl.resize(n, ns * L), Hl.resize(n, ne * L);
        auto put = [&](double& to, const Interval& v, double scale) {
          to = v.mid();
          rem3 += Interval(radius_about(v, to)) * Interval(scale);
        };
        for (int i = 0; i < n; ++i) {
          for (int jj = 0; jj < ns; ++jj) {
            const int j = layout.at(space_.full_index[s_index_[jj]]).k;
            put(Bm(i, jj), -(ksg * iv_.dD(i, j)), 1.0);
            for (int b = 0; b < L; ++b) put(Bl(i, jj * L + b), -(ksg * fo_.dD(i, j).g[yl[b]]), r[yl[b]]);
          }
          for (int a = 0; a < ne; ++a) {
            const int k = edot_index_[a];
            put(Gm(i, a), fc_.n[i].g[k], 1.0);
            for (int b = 0; b < L; ++b)
              put(Hl(i, a * L + b), edot_h_[(static_cast<size_t>(i) * m_ + k) * m_ + yl[b]], r[yl[b]]);
          }
        }
      }
      Interval quad_sum(0.0);
      Interval rest(0.0);  // exact: the y remainders (as in `remainder`, without e' and s), any pattern
      for (int e = 0; e < entries; ++e) {
        const F& f = fo_entry(e);
        const Interval& ac = vec ? iv_.n[e] : iv_.dD(e % n, e / n);
        am[e] = ac.mid();
        Interval acc(radius_about(ac, am[e]));
        if (vec) acc += Interval(cq[e]);  // Coulomb friction's remainder (0 without it)
        Interval acc2 = acc;
        for (int k = 0; k < m_; ++k) {
          const Interval& g = f.g[k];
          Je(e, k) = g.mid();
          const double rg = radius_about(g, Je(e, k));
          acc += Interval(rg) * Interval(width[k]);
          if (!is_s_[k]) acc2 += Interval(rg) * Interval(width[k]);
          if (vec && !analytic_[k]) smear[k] += (Interval(rg) * Interval(r[k])).hi;  // the remainder's source
        }
        if (vec) quad_sum += Interval(quad[e].mag());  // added per sign pattern below
        remainder += acc;
        remainder2 += acc2;
        if (exact) {
          rest += Interval(radius_about(ac, am[e])) + Interval(cq[e]);
          for (int k : yl) rest += Interval(radius_about(f.g[k], Je(e, k))) * Interval(r[k]);
        }
        // N_inf: the box's value is n at e' = s = 0 only, so no sign is fixed (all enumerated).
        u[e] = vec ? 0.0 : f.v.lo >= 0 ? 1.0 : f.v.hi <= 0 ? -1.0 : 0.0;
        if (u[e] == 0.0) ambiguous.push_back(e);
      }
      if (!vec && ambiguous.size() <= 10) {
        // M_inf: the same maximum over the patterns, with the sums in double and their rounding
        // bounded once per box (the hot loop of an M_inf box: up to 2^9 patterns of n^2 m terms).
        // Each term u_e x_e is exact (u_e = +-1), so a recursive sum of N of them is within
        // (N - 1) 2^-53 / (1 - (N - 1) 2^-53) sum_e |x_e| <= N 2^-52 sum_e |x_e| of the exact one
        // (Higham, Accuracy and Stability, (4.4); an addition's result is exact when subnormal).
        // So |d_k| <= |fl(d_k)| + err_k, and the pattern's bound is rounded up from there.
        const Interval rel = Interval(static_cast<double>(entries + 1)) * Interval(std::ldexp(1.0, -52));
        double err_k[K], err_a;
        {
          Interval sa(0.0);
          for (int e = 0; e < entries; ++e) sa += Interval(std::fabs(am[e]));
          err_a = (rel * sa).hi;
          for (int k = 0; k < m_; ++k) {
            Interval sk(0.0);
            for (int e = 0; e < entries; ++e) sk += Interval(std::fabs(Je(e, k)));
            err_k[k] = (rel * sk).hi;
          }
        }
        enum_upper = -kInf;
        const long patterns = 1L << ambiguous.size();
        double d[K];
        for (long p = 0; p < patterns; ++p) {
          for (size_t a = 0; a < ambiguous.size(); ++a) u[ambiguous[a]] = (p >> a) & 1 ? 1.0 : -1.0;
          double va = 0;
          for (int e = 0; e < entries; ++e) va += u[e] * am[e];
          for (int k = 0; k < m_; ++k) d[k] = 0;
          for (int e = 0; e < entries; ++e) {
            const double ue = u[e];
            for (int k = 0; k < m_; ++k) d[k] += ue * Je(e, k);
          }
          Interval val = Interval(va) + Interval(err_a);
          for (int k = 0; k < m_; ++k) val += (Interval(std::fabs(d[k])) + Interval(err_k[k])) * Interval(width[k]);
          const double ub = (val + remainder).hi;
          if (!(enum_upper >= ub)) {
            enum_upper = ub;
            for (int k = 0; k < m_; ++k) enum_cp[k] = c[k] + (d[k] >= 0 ? 1.0 : -1.0) * width[k];
          }
        }
      } else if (ambiguous.size() <= 10) {
        enum_upper = -kInf;
        const long patterns = 1L << ambiguous.size();
        for (long p = 0; p < patterns; ++p) {
          for (size_t a = 0; a < ambiguous.size(); ++a) u[ambiguous[a]] = (p >> a) & 1 ? 1.0 : -1.0;
          Interval val(0.0);
          for (int e = 0; e < entries; ++e) val += Interval(u[e]) * Interval(am[e]);
          double sg[K];
          for (int k = 0; k < m_; ++k) {
            Interval d(0.0);
            for (int e = 0; e < entries; ++e) d += Interval(u[e]) * Interval(Je(e, k));
            val += Interval(d.mag()) * Interval(width[k]);
            sg[k] = d.mid() >= 0 ? 1.0 : -1.0;
          }
          // The quadratic part of n, -D^-1 Gamma[e', e'] = -(z^T N_i z)_i: for this pattern,
          // u^T of it is z^T P z with P = -sum_i u_i N_i, at most sum_j max(0, P_jj) +
          // sum_{j != k} |P_jk| over the box |z| <= 1 (z_j^2 in [0, 1], z_j z_k in [-1, 1]), and at
          // most sum_i |q_i| (the box enclosure's magnitudes, sign-blind).
          Interval qpart = quad_sum;
          MatNT<Interval> P;  // the pattern's quadratic form, once (qpart, qface, the cell form)
          if (vec && have_qm) {
            P = quadratic_pattern_matrix(qm, u.data());
            const Interval qb = quadratic_pattern_upper(P);
            if (qb.hi < qpart.hi) qpart = qb;
          }
          // qface: the quadratic part on the face of the e' box where the pattern's maximum lies
          // (quadratic_face_upper). For fixed y and s, f is tau^T A(y)^T u + tau^T P(y) tau plus
          // terms free of tau (n has no e'-s product), and A(y)^T u lies in the box's enclosure of
          // u^T n's e' gradient, so max over tau of f is at most the linear part's own maximum
          // (which the forms below take over the whole box, a superset) plus qface. Unlike qpart
          // it keeps P's negative diagonal on the fixed coordinates. Not with Coulomb friction,
          // whose part also moves with e'.
          Interval qface = qpart;
          if (vec && have_qm && !coulomb_ && static_cast<int>(edot_index_.size()) == n) {
            Interval slope[kMaxDof];
            for (size_t a = 0; a < edot_index_.size(); ++a) {
              Interval d(0.0);
              for (int e = 0; e < entries; ++e) d += Interval(u[e]) * fo_.n[e].g[edot_index_[a]];
              slope[edot_joint[a]] = d;
            }
            const Interval qf = quadratic_face_upper(P, slope);
            if (qf.hi < qface.hi) qface = qf;
          }
          // Coulomb friction's part for this pattern: max over t of -u^T (cshift + sum_j t_j ccol_j)
          Interval cpat(0.0);
          if (vec && ccol_mid.cols() > 0) {
            for (int e = 0; e < entries; ++e) cpat -= Interval(u[e]) * Interval(cshift_mid[e]);
            for (int j = 0; j < ccol_mid.cols(); ++j) {
              Interval d(0.0);
              for (int e = 0; e < entries; ++e) d += Interval(u[e]) * Interval(ccol_mid(e, j));
              cpat += Interval(d.mag());
            }
          }
          double ub = (val + remainder + qface + cpat).hi;
          if (structured) {
            Interval val2(0.0);
            for (int e = 0; e < entries; ++e) val2 += Interval(u[e]) * Interval(am[e]);
            for (int k = 0; k < m_; ++k) {
              if (is_s_[k]) continue;
              Interval d(0.0);
              for (int e = 0; e < entries; ++e) d += Interval(u[e]) * Interval(Je(e, k));
              val2 += Interval(d.mag()) * Interval(width[k]);
            }
            for (int col = 0; col < Js.cols(); ++col) {
              Interval d(0.0);
              for (int e = 0; e < entries; ++e) d += Interval(u[e]) * Interval(Js(e, col));
              val2 += Interval(d.mag());
            }
            for (int col = 0; col < Jb.cols(); ++col) {
              Interval d(0.0);
              for (int e = 0; e < entries; ++e) d += Interval(u[e]) * Interval(Jb(e, col));
              val2 += Interval(d.mag());
            }
            ub = std::min(ub, (val2 + remainder2 + qface + cpat).hi);
          }
          if (exact) {
            const int L = static_cast<int>(yl.size());
            Interval base(0.0);
            for (int e = 0; e < entries; ++e) base += Interval(u[e]) * Interval(am[e]);
            // u^T of every column, once per pattern
            auto uT = [&](const Eigen::MatrixXd& M, int col) {
              Interval d(0.0);
              for (int e = 0; e < entries; ++e) d += Interval(u[e]) * Interval(M(e, col));
              return d;
            };
            Interval uB[kMaxDof], uG[kMaxDof], uJ[K], uBl[kMaxDof][K], uHl[kMaxDof][K];
            for (int j = 0; j < ns; ++j) {
              uB[j] = uT(Bm, j);
              for (int b = 0; b < L; ++b) uBl[j][b] = uT(Bl, j * L + b);
            }
            for (int a = 0; a < ne; ++a) {
              uG[a] = uT(Gm, a);
              for (int b = 0; b < L; ++b) uHl[a][b] = uT(Hl, a * L + b);
            }
            for (int b = 0; b < L; ++b) uJ[b] = uT(Je, yl[b]);
            // The largest over the vertices (sigma, tau) of sigma^T uB + sum_l r_l |u^T (J_l + B'_l sigma + H_l tau)|,
            // with tau^T uG (most_g) and without it (most_y, for the bound below); the tau sums are
            // formed once per pattern (n <= 4: at most 16 vertices each).
            double most_g = -kInf, most_y = -kInf;
            {
              Interval tg[16], th[16][K], ps[K];
              for (int tp = 0; tp < (1 << ne); ++tp) {
                tg[tp] = Interval(0.0);
                for (int b = 0; b < L; ++b) th[tp][b] = Interval(0.0);
                for (int a = 0; a < ne; ++a) {
                  const Interval sg((tp >> a) & 1 ? 1.0 : -1.0);
                  tg[tp] += sg * uG[a];
                  for (int b = 0; b < L; ++b) th[tp][b] += sg * uHl[a][b];
                }
              }
              for (int sp = 0; sp < (1 << ns); ++sp) {
                Interval vs(0.0);
                for (int b = 0; b < L; ++b) ps[b] = uJ[b];
                for (int j = 0; j < ns; ++j) {
                  const Interval sg((sp >> j) & 1 ? 1.0 : -1.0);
                  vs += sg * uB[j];
                  for (int b = 0; b < L; ++b) ps[b] += sg * uBl[j][b];
                }
                for (int tp = 0; tp < (1 << ne); ++tp) {
                  Interval vy = vs;
                  for (int b = 0; b < L; ++b) vy += Interval((ps[b] + th[tp][b]).mag()) * Interval(r[yl[b]]);
                  most_y = std::max(most_y, vy.hi);
                  most_g = std::max(most_g, (vy + tg[tp]).hi);
                }
              }
            }
            ub = std::min(ub, (Interval(most_g) + base + rest + rem3 + qface + cpat).hi);
            // e''s linear part with the quadratic part, apart from the rest: at the e'-vertex the
            // linear part favours, -D^-1 Gamma[e', e'] can be far below qpart, which raises P's
            // negative diagonal to 0 (on paper3dof's last box, split 10 ms with payload, qpart was
            // 0.27 rad/s^2 of a 0.97 gap). So also
            //   max_{sigma, tau} [sigma^T uB + sum_l r_l |u^T (J_l + B'_l sigma + H_l tau)|]
            //     + max over the e' box of [tau^T uG + tau^T P tau],      P = -sum_i u_i N_i,
            // the second over kEdotCells^n cells of the e' box: on a cell with centre tc and
            // half-width rho, tau = tc + d with |d_a| <= rho, and
            //   tau^T uG + tau^T P tau = f(tc) + (uG + 2 P tc)^T d + d^T P d
            //                          <= f(tc) + sum_a |uG_a + 2 (P tc)_a| rho + rho^2 qpart
            // (d^T P d is homogeneous of degree 2, qpart bounds it over |d| <= 1). Each maximum is
            // taken on its own, so their sum bounds the maximum of the sum. Coupling them per cell
            // (the y term at the cell's centre, widened by rho) was tried: more boxes and time.
            if (have_qm) {
              const double bestF = linear_quadratic_box_upper(uG, P, qpart.hi, kEdotCells);
              ub = std::min(ub, (Interval(most_y) + Interval(bestF) + base + rest + rem3 + cpat).hi);
            }
          }
          if (!(enum_upper >= ub)) {  // the largest over the patterns (f is their maximum)
            enum_upper = ub;
            for (int k = 0; k < m_; ++k) enum_cp[k] = c[k] + sg[k] * width[k];
          }
        }
      }
    }
    // M_inf only (for N_inf the box holds e' = s = 0, so these would bound that slice only).
    if (!vec) {
      Interval G[K];
      Interval natural(0.0);
      for (int e = 0; e < entries; ++e) {
        const Interval& a = fo_entry(e).v;
        natural += Interval(a.mag());
        const Interval sg = a.lo >= 0 ? Interval(1.0) : a.hi <= 0 ? Interval(-1.0) : Interval(-1.0, 1.0);
        // the gradient at every point of the box (gbox_ where the second-order form ran)
        for (int k = 0; k < m_; ++k)
          G[k] += sg * (gbox_ok_ ? gbox(e % n, e / n, k) : fo_entry(e).g[k]);
      }
      Interval slope(0.0);
      for (int k = 0; k < m_; ++k) {
        // Increasing in z_k on the whole box: the max is on that face. (Collapsing the box onto
        // it, as for M, was tried: at 10 ms it cost more boxes than it saved.)
        if (G[k].lo > 0) cp[k] = hi[k];
        else if (G[k].hi < 0) cp[k] = lo[k];
        else {
          const Interval t = Interval(G[k].mag()) * Interval(r[k]);
          slope += t;
          smear[k] = t.hi;
        }
      }
      bool moved = false;
      for (int j = 0; j < m_; ++j) moved = moved || cp[j] != c[j];
      bool point_ok = centre_ok;
      if (moved) {
        for (int j = 0; j < m_; ++j) zc[j] = Interval(cp[j]);
        to_full(zc, cell, xc);
        point_ok = ivp_.evaluate(xc, cell, vec);
        if (point_ok && hull_) ivp_.resample(*hull_);  // the face point's value for every D^_d of the hull
      }
      if (point_ok) {
        const DisturbanceEnclosure<Interval>& at = moved ? ivp_ : iv_;
        Interval f(0.0);
        for (int e = 0; e < entries; ++e) f += Interval((vec ? at.n[e] : at.dD(e % n, e / n)).mag());
        upper = (f + slope).hi;
      }
      upper = std::min(upper, natural.hi);
    }
    if (enum_upper < upper) {
      upper = enum_upper;
      std::copy(enum_cp, enum_cp + m_, cp);
    }
  }
  try_lower(cell, cp);
  // Where D varies most, weighted by ||C||_inf (C ~ D^-1, the preconditioner): the width of
  // every solve with D grows with ||C|| times D's variation, so a coordinate that moves D
  // widens every gradient enclosure, not only its own.
  {
    double cn = 0;
    for (int i = 0; i < n; ++i) { double rs = 0; for (int j = 0; j < n; ++j) rs += std::fabs(fo_.pre.C(i, j)); cn = std::max(cn, rs); }
    for (int k = 0; k < m_; ++k) {
      if (analytic_.size() && analytic_[k]) continue;
      double dv = 0;
      for (int i = 0; i < n; ++i) for (int j = 0; j < n; ++j) dv += fo_.D(i, j).g[k].mag() * r[k];
      smear[k] += dv * cn;
    }
  }
  // Over several cells the held values' hulls widen the centre's own enclosure: that width is
  // t's to remove (run() splits such a box's cells when t is chosen).
  if (window && t_z_ >= 0 && centre_ok && space_.needs_n)
    for (int i = 0; i < n; ++i) smear[t_z_] += iv_.n[i].rad();
  int split = -1;
  double most = 0;
  for (int k = 0; k < m_; ++k)
    if (smear[k] > most) most = smear[k], split = k;
  Bounded out{upper, split};
  for (int k = 0; k < m_; ++k)
    if (!in_ball_[k] && !(analytic_.size() && analytic_[k]) && hi[k] > lo[k] && !(window && k == t_z_)) out.dir[k] = dir[k];
  return out;
}

// The paper variant's M and M_inf: e ranges over [-pi, pi]^n, so every cell's set of
// configurations is the whole torus and (35) depends on the cell only through D^_d of its
// held sample. run() would cover the torus once per cell (201 cells at 10 ms: no finite bound
// within 40 000 boxes); here one tree of boxes in (e, parameters, payload), at cell 0's t,
// carries the cells still open on it with each one's bound. A box is evaluated once (D, its
// preconditioner, the centre) and dD resampled per open cell (DisturbanceEnclosure::resample);
// a cell whose bound on the box is within the tolerance of the lower bound is settled there and
// leaves the box's descendants. Boxes are counted per cell bounded, as in run().
template <int K>
CertifiedBound Solver<K>::run_torus(double lower) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  CertifiedBound out;
  out.kind = space_.kind;
  best_lower_ = lower;
  const int cells = pr_.samples();
  cell_lower_.assign(cells, 0.0);
  std::vector<double> cell_upper(cells, 0.0);
  torus_qd_.assign(cells, VecN::Zero(pr_.n));
  for (int k = 0; k < cells; ++k) {
    VecNT<Interval> q, qd, qdd;
    desired_enclosure(pr_.trajectory_spec, pr_.trajectory.get(), Interval(t_lo(k)), q, qd, qdd);
    for (int i = 0; i < pr_.n; ++i) torus_qd_[k][i] = q[i].mid();
  }
  struct Box {
    std::vector<double> lo, hi;
    std::vector<std::pair<int, double>> open;  // (cell, its upper bound on the box)
  };
  std::vector<Box> boxes;
  std::vector<int> free_ids;
  struct Entry {
    double upper;
    int id, split;
    bool operator<(const Entry& o) const { return upper < o.upper; }
  };
  std::priority_queue<Entry> heap;
  double settled = 0;
  auto settle = [&](int cell, double u) {
    settled = std::max(settled, u);
    cell_upper[cell] = std::max(cell_upper[cell], u);
  };
  // Bounds every cell open on the parent over the box [lo, hi]; keeps those above the threshold.
  // (Bounding only the cell with the largest bound, the others keeping their parent's, was tried:
  // a child's bounds nearly all fall below its parent's largest, so as many cells were bounded.)
  auto consider = [&](std::vector<double>& lo, std::vector<double>& hi,
                      const std::vector<std::pair<int, double>>& parent_open) {
    Box b;
    double top = -1;
    int split = -1;
    reuse_ = false;
    // Where no cell has a bound yet (the root, or D unproven on the parent), the box is bounded
    // once for the hull of the open cells' D^_d, which every cell inherits: until D is proven
    // positive definite on a cover of the torus, boxes cost one bound instead of one per cell.
    bool unbounded = parent_open.size() > 1;
    for (const auto& [cell, parent] : parent_open) unbounded = unbounded && !std::isfinite(parent);
    for (const auto& [cell, parent] : parent_open) {
      const Bounded r = bound(cell, lo.data(), hi.data(), parent);
      ++out.boxes;
      if (!reuse_ && !reuse_box_ok_) {  // D not proven positive definite: no cell is bounded here
        b.open = parent_open;
        top = std::numeric_limits<double>::infinity(), split = r.split;
        break;
      }
      reuse_ = true;
      if (unbounded) {
        MatNT<Interval> hull(pr_.n, pr_.n);
        for (int i = 0; i < pr_.n; ++i)
          for (int j = 0; j < pr_.n; ++j) {
            double l = kInfinity, h = -kInfinity;
            for (const auto& [k, pk] : parent_open) l = std::min(l, pr_.Dhat[k](i, j)), h = std::max(h, pr_.Dhat[k](i, j));
            hull(i, j) = Interval(l, h);
          }
        hull_ = &hull;
        const Bounded rh = bound(cell, lo.data(), hi.data(), parent);
        hull_ = nullptr;
        ++out.boxes;
        top = std::max(r.upper, rh.upper), split = rh.split;
        for (const auto& [k, pk] : parent_open) b.open.push_back({k, k == cell ? std::min(r.upper, rh.upper) : rh.upper});
        if (!(top > settle_level())) {
          for (const auto& [k, u] : b.open) settle(k, u);
          b.open.clear();
        }
        break;
      }
      const double u = std::min(r.upper, parent);  // the parent's bound holds on the box too
      if (u <= settle_level()) {
        settle(cell, u);
        continue;
      }
      b.open.push_back({cell, u});
      if (u > top) top = u, split = r.split;
    }
    reuse_ = false;
    if (b.open.empty()) return;
    b.lo = std::move(lo), b.hi = std::move(hi);
    int id;
    if (!free_ids.empty()) {
      id = free_ids.back();
      free_ids.pop_back();
      boxes[id] = std::move(b);
    } else {
      id = static_cast<int>(boxes.size());
      boxes.push_back(std::move(b));
    }
    heap.push({top, id, split});
  };
  {
    std::vector<double> lo(m_), hi(m_, 1.0);
    for (int j = 0; j < m_; ++j) lo[j] = space_.z_lower[j];
    for (int j = 0; j < m_; ++j)
      if (pr_.layout().at(space_.full_index[j]).group == SearchLayout::Group::Time) lo[j] = hi[j] = 0.0;
    std::vector<std::pair<int, double>> all;
    for (int k = 0; k < cells; ++k) all.push_back({k, std::numeric_limits<double>::infinity()});
    consider(lo, hi, all);
  }
  out.status = "budget";
  while (true) {
    // A box's cells whose bound fell within the tolerance of a raised lower bound settle.
    while (!heap.empty() && heap.top().upper <= settle_level()) {
      for (const auto& [cell, u] : boxes[heap.top().id].open) settle(cell, u);
      free_ids.push_back(heap.top().id);
      heap.pop();
    }
    if (heap.empty()) {
      out.status = "converged";
      break;
    }
    if (out_of_budget(out, start)) break;
    const Entry top = heap.top();
    heap.pop();
    Box parent = std::move(boxes[top.id]);
    free_ids.push_back(top.id);
    const int k = top.split;
    if (k < 0) {  // exact on the box yet above the threshold
      for (const auto& [cell, u] : parent.open) settle(cell, u);
      continue;
    }
    std::vector<double> l1 = parent.lo, h1 = parent.hi, l2 = parent.lo, h2 = parent.hi;
    const double mid = 0.5 * l1[k] + 0.5 * h1[k];
    h1[k] = mid, l2[k] = mid;
    consider(l1, h1, parent.open);
    consider(l2, h2, parent.open);
  }
  out.upper = std::max(settled, heap.empty() ? 0.0 : heap.top().upper);
  for (; !heap.empty(); heap.pop())
    for (const auto& [cell, u] : boxes[heap.top().id].open) cell_upper[cell] = std::max(cell_upper[cell], u);
  finish(out, cell_upper, start,
         "box of configurations (its enclosure there is too wide; every configuration is bounded for each of "
         "the " + std::to_string(cells) + " held samples, a box counted once per sample: more boxes, "
         "--certify-budget, split it further)");
  return out;
}

template <int K>
CertifiedBound Solver<K>::run(double lower) {
  if (torus_) return run_torus(lower);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  CertifiedBound out;
  out.kind = space_.kind;
  best_lower_ = lower;
  cell_lower_.assign(pr_.samples(), 0.0);
  std::vector<double> cell_upper(pr_.samples(), 0.0);  // settled boxes, per cell
  // Box storage: lo then hi, m_ doubles each, in one pool with a free list.
  std::vector<double> pool;
  std::vector<int> cells, lasts, free_ids;
  struct Entry {
    double upper;
    int id, split;
    bool operator<(const Entry& o) const { return upper < o.upper; }
  };
  std::priority_queue<Entry> heap;
  double settled = 0;  // max upper of the boxes dropped below the stopping threshold
  auto store = [&](int cell, int last, const double* lo, const double* hi) {
    int id;
    if (!free_ids.empty()) {
      id = free_ids.back();
      free_ids.pop_back();
    } else {
      id = static_cast<int>(cells.size());
      cells.push_back(0), lasts.push_back(0);
      pool.resize(pool.size() + 2 * m_);
    }
    cells[id] = cell, lasts[id] = last;
    std::copy(lo, lo + m_, pool.begin() + 2L * m_ * id);
    std::copy(hi, hi + m_, pool.begin() + 2L * m_ * id + m_);
    return id;
  };
  // `parent`: the upper bound of the box this one was split from, which holds on it too (a
  // child's own bound can come out larger: the forms are not monotone in the box).
  // A box of cells cell..last (one cell where last == cell): see last_.
  auto settle_cells = [&](int cell, int last, double u) {
    for (int k = cell; k <= last; ++k) cell_upper[k] = std::max(cell_upper[k], u);
  };
  auto consider = [&](int cell, int last, double* lo, double* hi, double parent) {
    if (!tighten(lo, hi)) return;  // misses the ball: no point of the set
    last_ = last;
    Bounded b = bound(cell, lo, hi, parent);
    ++out.boxes;
    // Monotone in a coordinate on the whole box: the maximum over the box is on that face, so
    // the box is replaced by the face (bounded again: it is thinner). At most m_ rounds.
    for (int round = 0; round < m_; ++round) {
      bool moved = false;
      for (int k = 0; k < m_; ++k)
        if (b.dir[k] != 0) {
          if (b.dir[k] > 0) lo[k] = hi[k];
          else hi[k] = lo[k];
          moved = true;
        }
      if (!moved) break;
      b.upper = std::min(b.upper, parent);  // the face is in the box: its bound holds there
      parent = b.upper;
      b = bound(cell, lo, hi, parent);
      ++out.boxes;
    }
    last_ = -1;
    b.upper = std::min(b.upper, parent);
    if (b.upper <= settle_level()) {
      settled = std::max(settled, b.upper);
      settle_cells(cell, last, b.upper);
      return;
    }
    heap.push({b.upper, store(cell, last, lo, hi), b.split});
  };
  std::vector<double> lo(m_), hi(m_);
  auto root = [&](int cell, int last) {
    for (int j = 0; j < m_; ++j) lo[j] = space_.z_lower[j], hi[j] = 1.0;
    for (int j : s_index_) lo[j] = hi[j] = 0.0;
    for (int j : edot_index_) lo[j] = hi[j] = 0.0;
    consider(cell, last, lo.data(), hi.data(), std::numeric_limits<double>::infinity());
  };
  // N, N_inf: root boxes over the cells of about root_span each (t over their union, the held
  // values as their hulls); a split in t of such a box splits its cells in two, down to one cell
  // per box, where t splits as any coordinate (see window_cells).
  // Not on long chains (the subset mode): on puma560 at 10 ms, 120 s per bound, they took N from
  // 4.22 to 10.4 % and N_inf from 21.6 to 38.3 % (21 December 2026).
  const int window = space_.needs_n && t_z_ >= 0 && !subset_ ? window_cells(pr_.tbeta, opt_.root_span) : 1;
  for (int cell = 0; cell < pr_.samples(); cell += window) root(cell, std::min(pr_.samples() - 1, cell + window - 1));
  out.status = "budget";
  while (true) {
    if (heap.empty() || heap.top().upper <= settle_level()) {
      out.status = "converged";
      break;
    }
    if (out_of_budget(out, start)) break;
    const Entry top = heap.top();
    heap.pop();
    const int cell = cells[top.id], last = lasts[top.id];
    const double* box = pool.data() + 2L * m_ * top.id;
    std::vector<double> l1(box, box + m_), h1(box + m_, box + 2 * m_);
    free_ids.push_back(top.id);
    int k = top.split;
    if (k < 0) {  // exact on the box yet above the threshold: the lower bound is the problem
      settled = std::max(settled, top.upper);
      settle_cells(cell, last, top.upper);
      continue;
    }
    std::vector<double> l2 = l1, h2 = h1;
    if (k == t_z_ && last > cell) {
      // t over several cells (its z the whole union: never split otherwise): the cells in two
      const int mid = cell + (last - cell) / 2;
      consider(cell, mid, l1.data(), h1.data(), top.upper);
      consider(mid + 1, last, l2.data(), h2.data(), top.upper);
      continue;
    }
    const double mid = 0.5 * l1[k] + 0.5 * h1[k];
    h1[k] = mid, l2[k] = mid;
    consider(cell, last, l1.data(), h1.data(), top.upper);
    consider(cell, last, l2.data(), h2.data(), top.upper);
  }
  out.upper = std::max(settled, heap.empty() ? 0.0 : heap.top().upper);
  for (; !heap.empty(); heap.pop()) settle_cells(cells[heap.top().id], lasts[heap.top().id], heap.top().upper);
  finish(out, cell_upper, start, "box (its enclosure there is too wide; more boxes, --certify-budget, split it further)");
  return out;
}

template <int K>
void Solver<K>::finish(CertifiedBound& out, const std::vector<double>& cell_upper,
                       std::chrono::steady_clock::time_point start, const std::string& where) const {
  for (int cell = 0; cell < pr_.samples(); ++cell)
    out.cells.push_back({cell, t_lo(cell), t_hi(cell), cell_lower_[cell], cell_upper[cell]});
  if (!std::isfinite(out.upper))
    out.reason = "no finite upper bound within " + std::to_string(out.boxes) +
                 " boxes: D was not proven positive definite on some " + where;
  out.lower = best_lower_;
  out.lower_x = best_x_;
  out.lower_sample = best_sample_;
  out.gap = out.lower > 0 ? (out.upper - out.lower) / out.lower : std::numeric_limits<double>::infinity();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

constexpr int kMaxFree = 56;  // the Panda's N: 51

int free_coordinates(const BoundTask& task) {
  return SearchSpace(*task.problem, task.neighbourhood, task.gamma, task.kind).free();
}

/// fn(solver) with the smallest Solver<K> for m <= kMaxFree free coordinates.
template <class Fn>
auto with_solver(const BoundTask& task, const CertifyOptions& options, int m, Fn fn) {
  if (m <= 16) {
    Solver<16> s(task, options);
    return fn(s);
  }
  if (m <= 24) {
    Solver<24> s(task, options);
    return fn(s);
  }
  if (m <= 48) {
    Solver<48> s(task, options);
    return fn(s);
  }
  Solver<56> s(task, options);
  return fn(s);
}

}  // namespace

CertifiedBound certify_bound(const BoundTask& task, double lower, const CertifyOptions& options) {
  CertifiedBound out;
  out.kind = task.kind;
  out.lower = lower;
  if (!certifiable(task.kind)) {
    out.status = "unsupported";
    out.reason = std::string(to_string(task.kind)) + " is not certified by this version";
    return out;
  }
  // Coulomb friction: N and N_inf hold its velocity at q'_d in the structured part of (34) and
  // bound the rest as a remainder (Solver, DisturbanceEnclosure::coulomb_split).
  const int m = free_coordinates(task);
  if (m > kMaxFree) {
    out.status = "unsupported";
    out.reason = std::to_string(m) + " free variables: at most " + std::to_string(kMaxFree) + " are supported";
    return out;
  }
  return with_solver(task, options, m, [&](auto& solver) { return solver.run(lower); });
}

namespace {
// The free coordinates of the task's set, checked against a box given by a caller.
int checked_box_size(const char* who, const BoundTask& task, const std::vector<double>& lo,
                     const std::vector<double>& hi) {
  const int m = free_coordinates(task);
  if (static_cast<int>(lo.size()) != m || static_cast<int>(hi.size()) != m)
    throw std::invalid_argument(std::string(who) + ": the box has " + std::to_string(lo.size()) +
                                " coordinates, the set " + std::to_string(m));
  if (m > kMaxFree) throw std::invalid_argument(std::string(who) + ": " + std::to_string(m) + " free variables");
  return m;
}
}  // namespace

double certify_box_upper(const BoundTask& task, int cell, const std::vector<double>& lo,
                         const std::vector<double>& hi, double lower, double parent, const CertifyOptions& options,
                         int last) {
  const int m = checked_box_size("certify_box_upper", task, lo, hi);
  if (last > cell && !(last < task.problem->samples()))
    throw std::invalid_argument("certify_box_upper: cells " + std::to_string(cell) + ".." + std::to_string(last) +
                                " outside the problem's " + std::to_string(task.problem->samples()));
  return with_solver(task, options, m, [&](auto& solver) { return solver.box_upper(cell, lo, hi, lower, parent, last); });
}

BoxCoefficients certify_box_coefficients(const BoundTask& task, int cell, const std::vector<double>& lo,
                                         const std::vector<double>& hi, double lower, double parent,
                                         const CertifyOptions& options) {
  const int m = checked_box_size("certify_box_coefficients", task, lo, hi);
  return with_solver(task, options, m,
                     [&](auto& solver) { return solver.box_coefficients(cell, lo, hi, lower, parent); });
}

std::vector<CertifiedBound> certify_bounds(const std::vector<BoundTask>& tasks,
                                           const std::vector<double>& lowers,
                                           const CertifyOptions& options, int threads,
                                           const std::function<void()>& on_done) {
  return certify_bounds(tasks, lowers, std::vector<CertifyOptions>(tasks.size(), options), threads, on_done);
}

std::vector<CertifiedBound> certify_bounds(const std::vector<BoundTask>& tasks,
                                           const std::vector<double>& lowers,
                                           const std::vector<CertifyOptions>& options, int threads,
                                           const std::function<void()>& on_done) {
  // The bounds with the larger box budget first (the longest-first rule, as compute_bounds does
  // for the sampled search), in task order among equal budgets: the default analyze's decided
  // bounds (a tenth of the budget) then fill the gaps while the full-budget ones run. In task
  // order the default analyze of paper3dof can start its 50 ms split N (4 s) behind the decided
  // bounds and end with it alone: in turns (22 December 2026) 10.17, 9.99, 8.98 s in task order
  // against 9.60, 9.64, 9.14 s, and in a faster spell 8.88-8.92 s both. Weighting N and N_inf
  // above M at equal budgets was tried: under --certify-all it started the tight variant's M at
  // 50 ms (12.8 s with its second-order form, the longest bound) last, 43.1 s against 41.5 s in
  // task order by the measured times. Results stay in task order and do not depend on the order
  // run; an exception is rethrown by task order, as before.
  std::vector<size_t> order(tasks.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return options.at(a).max_boxes > options.at(b).max_boxes; });
  std::vector<CertifiedBound> results(tasks.size());
  std::vector<std::exception_ptr> errors(tasks.size());
  parallel_for(tasks.size(), threads, [&](size_t j) {
    const size_t i = order[j];
    try {
      results[i] = certify_bound(tasks[i], i < lowers.size() ? lowers[i] : 0.0, options.at(i));
      if (on_done) on_done();
    } catch (...) {
      errors[i] = std::current_exception();  // rethrown below by task order
    }
  });
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

}  // namespace cdcsynth
