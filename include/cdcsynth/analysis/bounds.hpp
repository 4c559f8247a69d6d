#pragma once
// The disturbance bounds N, M (37)-(38) and N_inf, M_inf (57)-(58) for one lemma variant:
// maxima over t in the trajectory's span, the variant's neighbourhood of x_d(t), the s-set
// (||s|| <= gamma, or ||s||_inf <= gamma), the parameter box and the payload range.
// Quasi-random sampling (scrambled Halton, seeded) then local refinement from the best
// samples: NLopt BOBYQA on the boxes, Ipopt on the ball-constrained problems. Every value
// is attained at a feasible point, so each is a LOWER bound of the true maximum.
#include <limits>
#include <functional>
#include <string>
#include <vector>

#include "cdcsynth/analysis/disturbance.hpp"
#include "cdcsynth/analysis/lemma.hpp"

namespace cdcsynth {

enum class BoundKind { N, M, N_inf, M_inf };
const char* to_string(BoundKind k);  // "N", "M", "N_inf", "M_inf"

struct BoundArgmax {
  double t = 0;  // s
  int sample = 0;  // the held feedforward sample k (t in [k T_beta, (k+1) T_beta))
  VecN q, qd, e, edot, s;  // rad, rad/s, rad, rad/s, rad/s
  std::vector<double> relative;  // relative parameter errors, in the uncertainty set's order
  double payload = 0;            // kg
};

struct ConvergencePoint {
  long evaluations;
  double best;
};

/// One held-sample cell's share of a certified bound (certify.hpp): t in [t_lo, t_hi] with
/// sample k held.
/// `upper` is proven over the cell (the largest upper bound of its boxes when the search
/// stopped; a cell settled early below the stopping threshold keeps that coarser value), `lower`
/// the largest value attained at a point of the cell during the branch and bound (0 when no
/// box centre of the cell was evaluated).
struct CellBound {
  int sample = 0;
  double t_lo = 0, t_hi = 0;  // s
  double lower = 0;
  double upper = std::numeric_limits<double>::infinity();
};

struct BoundResult {
  BoundKind kind = BoundKind::N;
  double value = 0;    // rad/s^2 for N, N_inf; dimensionless for M, M_inf
  double sampled = 0;  // best quasi-random value before the local refinement
  BoundArgmax argmax;
  long evaluations = 0, sample_evaluations = 0;
  long best_at = 0;  // evaluation count when the final best was first reached
  std::vector<ConvergencePoint> history;  // best value against evaluations
  std::vector<double> restarts;           // value each local start reached
  std::string refinement;                 // "ipopt" | "nlopt-bobyqa"
  bool vacuous = false;  // the set contains every configuration with astronomically large velocities
  // Certification (certify.hpp): `value` above is the attained LOWER bound (with its argmax),
  // `upper` a proven upper bound of the true maximum (infinite when none was proven).
  double upper = std::numeric_limits<double>::infinity();
  double gap = std::numeric_limits<double>::infinity();  // (upper - value) / value
  long boxes = 0;
  double certify_seconds = 0;
  std::string certify_status = "not run";  // converged | budget | decided | vacuous | unsupported | not run
  std::string certify_note;
  // Per held-sample cell (CellBound above), in time order; the sampled value counts as
  // attained in its argmax's cell. Empty when not certified.
  std::vector<CellBound> cells;
};

struct BoundTask {
  const DisturbanceProblem* problem = nullptr;
  Neighbourhood neighbourhood;  // 2-norm form for N, M; infinity-norm box for N_inf, M_inf
  double gamma = 0.1;           // rad/s
  BoundKind kind = BoundKind::N;
  long budget = 20000;          // evaluations: 3/4 sampling, 1/4 local refinement
  unsigned seed = 1;
  int max_starts = 16;          // BOBYQA starts at most, from the best samples in distinct cells
};

/// The argmax record of a point x (full layout) with held sample `sample`.
BoundArgmax argmax_of(const DisturbanceProblem& problem, const std::vector<double>& x, int sample);

/// One bound, single-threaded (Ipopt calls behind the global Ipopt mutex).
BoundResult compute_bound(const BoundTask& task);

/// Many bounds on `threads` worker threads; the results are in task order and do not
/// depend on the number of threads. `on_done` (optional) is called, from the worker's
/// thread, as each bound ends: for progress.
std::vector<BoundResult> compute_bounds(const std::vector<BoundTask>& tasks, int threads = 2,
                                       const std::function<void()>& on_done = {});

}  // namespace cdcsynth
