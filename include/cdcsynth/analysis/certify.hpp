#pragma once
// Certified upper bounds of N (37), M (38), N_inf (57) and M_inf (58) by interval branch and bound over exactly
// the set the sampled search (bounds.hpp) maximises over: each held-sample cell of t, the
// variant's neighbourhood (balls handled exactly, see docs/analysis.md "Certified bounds"),
// the parameter box and the payload range. The upper bound is proven: every value of the
// bound on the set is <= upper (outward-rounded interval arithmetic, rigorous sin/cos).
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "cdcsynth/analysis/bounds.hpp"

namespace cdcsynth {

struct CertifyOptions {
  double tol = 0.01;          // stop when upper <= (1 + tol) lower; M, M_inf below 1: also
                              // 1 - upper >= (1 - lower)/(1 + tol) (the margin Corollaries 1-2 divide by)
  // The default stop is a box count, so a result does not depend on the machine's load
  // (about 2 s per bound on paper3dof here); a wall-clock limit is optional.
  long max_boxes = 40000;     // boxes bounded, per bound
  double max_seconds = std::numeric_limits<double>::infinity();  // wall-clock seconds, per bound
  // N, N_inf: n's and dD's gradient enclosures narrowed by their Hessian over the box
  // (certify.cpp, second_order_gradients), where the box coordinates (t, e, parameter errors,
  // payload) and e' are at most 13 (paper3dof: 10 + 3)
  bool second_order = true;
  // With more (puma560: 23 + 6, the Panda): the form over the 13 box coordinates of largest
  // remainder share, chosen per box, on the face where the others are at the centre
  bool second_order_subset = true;
  // M, M_inf: dD's gradient enclosures narrowed by the same form over every box coordinate (t, e,
  // parameter errors, payload; paper3dof: 10), near the lower bound (certify.cpp, kMatrixGateM);
  // not on the long chains. Off with second_order.
  bool second_order_matrix = true;
  // run_analysis (analysis.cpp): a bound whose every result already has an empty k_o interval
  // with the sampled lower bounds gets this share of max_boxes and max_seconds ("decided": no
  // upper bound can change a verdict or an interval). 1: every bound the full budget
  // (--certify-all).
  double decided_fraction = 0.1;
  // A decided bound with the second-order form (above); false: first-order forms only, about a
  // third of the time per box near the lower bound, for a looser bound no verdict rests on.
  bool decided_second_order = false;
  // N, N_inf: each root box covers the held-sample cells of this span of t at once (t over their
  // union, the held values as their hulls), split into single cells as the bound needs; 0: one
  // cell per root (certify.cpp, window_cells). Not on arms with more box coordinates than one
  // second-order form takes (puma560, the Panda), where it lost.
  double root_span = 0.05;  // s
};

struct CertifiedBound {
  BoundKind kind = BoundKind::M;
  double lower = 0;  // attained: the sampled value or a better box centre
  double upper = std::numeric_limits<double>::infinity();  // proven
  double gap = std::numeric_limits<double>::infinity();    // (upper - lower) / lower
  long boxes = 0;
  double seconds = 0;
  std::string status = "budget";  // converged | budget | unsupported (analysis.cpp adds decided)
  std::string reason;             // for unsupported: why no upper bound was attempted
  std::vector<double> lower_x;    // full layout of the lower point when a box centre beat `lower`
  int lower_sample = -1;
  std::vector<CellBound> cells;   // per held-sample cell (bounds.hpp), in time order (empty: not run)
};

/// Whether this kind is certified by this version (all four).
bool certifiable(BoundKind kind);

/// One bound; `lower` is a value already attained (the sampled search's), or 0.
CertifiedBound certify_bound(const BoundTask& task, double lower, const CertifyOptions& options);

/// For tests: the upper bound the branch and bound proves on one box [lo, hi] of held sample
/// `cell`'s set, in the normalised coordinates z of the set (src/analysis/search_space.hpp),
/// with `lower` as the lower bound so far and `parent` as the bound of the box it came from
/// (the second-order and refined forms of N run where parent <= 1.5 lower, or 3 lower on arms with
/// more box coordinates than one second-order form takes; the result is the box's own bound, not
/// capped by parent). Infinity where the box misses the set or D is not
/// proven positive definite on it.
/// With `last` > `cell` (N, N_inf): one box over held samples cell..last at once, as the branch and
/// bound's root boxes are (t's z then spans their cells' union, the held values enter as hulls).
double certify_box_upper(const BoundTask& task, int cell, const std::vector<double>& lo,
                         const std::vector<double>& hi, double lower, double parent,
                         const CertifyOptions& options = {}, int last = -1);

/// Testing: the coefficients of n's mean-value form on one N box as bound() narrows them with the
/// second-order form. Moving the box coordinates from the centre to any point z of the box one at a
/// time, in the order of `path` (e' and s held at 0), each step's change of n_i divided by
/// z_k - centre_k lies in [lo[i][k], hi[i][k]] (the mean value theorem on the step, with the
/// Hessian's enclosure along the earlier steps). Coordinates not on the path do not move (their
/// half-width is 0). `path` is empty where the second-order form did not run on the box.
/// On an M or M_inf box the rows are dD's entries, row i * n + j for dD(i, j), and grad_lo, grad_hi
/// enclose dD's gradient at every point of the box (what its monotonicity and slope forms use).
struct BoxCoefficients {
  std::vector<int> path;
  std::vector<double> centre, box_lo, box_hi;  // the box as bounded (tightened onto the balls)
  std::vector<std::vector<double>> lo, hi;
  std::vector<std::vector<double>> grad_lo, grad_hi;  // M, M_inf only
};
BoxCoefficients certify_box_coefficients(const BoundTask& task, int cell, const std::vector<double>& lo,
                                         const std::vector<double>& hi, double lower, double parent,
                                         const CertifyOptions& options = {});

/// Many bounds on `threads` threads, results in task order (independent of the thread count
/// except for the time budget). `on_done` (optional) is called, from the worker's thread, as
/// each bound ends: for progress.
std::vector<CertifiedBound> certify_bounds(const std::vector<BoundTask>& tasks,
                                           const std::vector<double>& lowers,
                                           const CertifyOptions& options, int threads = 2,
                                           const std::function<void()>& on_done = {});
/// The same, each task with its own options (`options[i]` for `tasks[i]`).
std::vector<CertifiedBound> certify_bounds(const std::vector<BoundTask>& tasks,
                                           const std::vector<double>& lowers,
                                           const std::vector<CertifyOptions>& options, int threads = 2,
                                           const std::function<void()>& on_done = {});

}  // namespace cdcsynth
