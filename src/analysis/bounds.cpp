#include "cdcsynth/analysis/bounds.hpp"

#include "cdcsynth/io/parallel.hpp"

#include <limits>

#include "cdcsynth/io/errors.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <numeric>
#include <thread>

#include "local_search.hpp"
#include "quasi_random.hpp"
#include "search_space.hpp"

namespace cdcsynth {

const char* to_string(BoundKind k) {
  switch (k) {
    case BoundKind::N: return "N";
    case BoundKind::M: return "M";
    case BoundKind::N_inf: return "N_inf";
    case BoundKind::M_inf: return "M_inf";
  }
  return "?";
}

BoundArgmax argmax_of(const DisturbanceProblem& pr, const std::vector<double>& x, int sample) {
  const int n = pr.n;
  const SearchLayout at = pr.layout();
  BoundArgmax a;
  a.t = x[SearchLayout::time()];
  a.sample = sample;
  const TrajectoryPoint d = pr.trajectory->at(a.t);
  a.e = Eigen::Map<const Eigen::VectorXd>(x.data() + at.e(), n);
  a.edot = Eigen::Map<const Eigen::VectorXd>(x.data() + at.edot(), n);
  a.s = Eigen::Map<const Eigen::VectorXd>(x.data() + at.s(), n);
  a.q = d.q + a.e;
  a.qd = d.qd + a.edot;
  a.relative.assign(x.begin() + at.relative(), x.begin() + at.relative() + pr.p);
  a.payload = x[at.payload()];
  return a;
}

namespace {

struct Refined {
  std::vector<double> x;  // full layout; the start when no point had a number
  double value = -1;
  long evaluations = 0;
};

// A local search over the cell of held sample `cell`, from and to full-layout points.
Refined refine(const SearchSpace& space, DisturbanceEvaluator& ev, const std::vector<double>& x0, int cell, long cap,
               LocalMethod method) {
  CellObjective f(space, ev, cell);
  const LocalSearchResult r = refine_locally(f, f.z_of(x0), cap, method);
  return {r.z.empty() ? x0 : f.x_of(r.z), r.value, r.evaluations};
}

}  // namespace

BoundResult compute_bound(const BoundTask& task) {
  const DisturbanceProblem& pr = *task.problem;
  const SearchSpace space(pr, task.neighbourhood, task.gamma, task.kind);
  DisturbanceEvaluator ev(pr);
  BoundResult r;
  r.kind = task.kind;
  r.vacuous = space.e_torus && space.needs_n;
  const bool balls = !space.balls.empty();
  r.refinement = balls ? "nlopt-bobyqa (radial map) + ipopt polish" : "nlopt-bobyqa";
  const long budget = std::max(task.budget, 8L);
  const long samples = std::max(1L, budget * 3 / 4);
  // Refinement: a quarter of what is left for one Ipopt polish on ball-constrained sets,
  // the rest for BOBYQA starts (at most kStartBudget evaluations each) from the best
  // samples in distinct held-sample cells, as many as the budget allows.
  const long refine_budget = budget - samples;
  const long ipopt_budget = balls ? std::max(1L, refine_budget / 4) : 0;
  const long bobyqa_budget = refine_budget - ipopt_budget;
  constexpr long kStartBudget = 400;

  // Quasi-random sampling of the whole set (t over the trajectory's span).
  const ScrambledHalton halton(space.cube_dimension(),
                               task.seed * 1000003ull + static_cast<unsigned>(task.kind));
  SpanObjective span(space, ev);
  const SampledMaximum sampled = sample_maximum(span, halton, samples);
  const std::vector<double>& values = sampled.values;
  double best = sampled.best;
  const long best_index = sampled.best_index;
  for (const auto& [points, value] : sampled.checkpoints) r.history.push_back({points, value});
  std::vector<double> u(space.cube_dimension());
  r.sampled = best;
  r.sample_evaluations = samples;
  r.best_at = best_index + 1;
  auto x_of = [&](long j) {
    halton.point(static_cast<std::uint64_t>(j + 1), u.data());
    std::vector<double> xs(pr.dimension());
    space.from_cube(u.data(), xs.data());
    return xs;
  };
  std::vector<double> best_x = x_of(best_index);
  int best_sample = pr.sample_index(best_x[0]);

  // Local refinement from the best samples, one per held-sample cell (distinct starts).
  std::vector<long> order(samples);
  std::iota(order.begin(), order.end(), 0L);
  const long keep = std::min<long>(samples, 64L * task.max_starts);
  std::partial_sort(order.begin(), order.begin() + keep, order.end(), [&](long a, long b) {
    return values[a] > values[b] || (values[a] == values[b] && a < b);
  });
  std::vector<int> cells;
  long evaluations = samples;
  for (long i = 0; i < keep && static_cast<int>(cells.size()) < task.max_starts &&
                   evaluations < samples + bobyqa_budget;
       ++i) {
    const std::vector<double> x0 = x_of(order[i]);
    const int cell = pr.sample_index(x0[0]);
    if (std::find(cells.begin(), cells.end(), cell) != cells.end()) continue;
    cells.push_back(cell);
    const long cap = std::min(kStartBudget, samples + bobyqa_budget - evaluations);
    const Refined local = refine(space, ev, x0, cell, cap, LocalMethod::Bobyqa);
    r.restarts.push_back(local.value);
    evaluations += local.evaluations;
    if (local.value > best) {
      best = local.value, best_x = local.x, best_sample = cell;
      r.best_at = evaluations;
    }
    r.history.push_back({evaluations, best});
  }
  if (balls) {  // Ipopt on the exact ball constraints from the best point (one call: it is serialised)
    const Refined local = refine(space, ev, best_x, best_sample, ipopt_budget, LocalMethod::Ipopt);
    r.restarts.push_back(local.value);
    evaluations += local.evaluations;
    if (local.value > best) {
      best = local.value, best_x = local.x;
      r.best_at = evaluations;
    }
    r.history.push_back({evaluations, best});
  }
  r.value = best;
  r.evaluations = evaluations;
  r.argmax = argmax_of(pr, best_x, best_sample);
  if (!(best >= 0.0)) {
    // No evaluation gave a number: the neighbourhood's radius overflows double (the paper's
    // epsilon of (17) beyond 10^308 for weakly damped K_v, K_p), so n is infinite on it.
    if (!r.vacuous)
      throw NumericalError(std::string("bound ") + to_string(task.kind) +
                           ": the disturbance is not finite anywhere in the neighbourhood");
    r.value = std::numeric_limits<double>::infinity();
  }
  return r;
}

std::vector<BoundResult> compute_bounds(const std::vector<BoundTask>& tasks, int threads,
                                       const std::function<void()>& on_done) {
  // Largest budgets first, the small ones (the paper variant's tenth) last, where they fill
  // the gaps while the last large bound runs: the longest-first rule, which shortens the
  // wall time when there are few more tasks than threads. Results stay in task order.
  std::vector<size_t> order(tasks.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return tasks[a].budget > tasks[b].budget; });
  std::vector<BoundResult> results(tasks.size());
  std::vector<std::exception_ptr> errors(tasks.size());
  parallel_for(tasks.size(), threads, [&](size_t j) {
    const size_t i = order[j];
    try {
      results[i] = compute_bound(tasks[i]);
      if (on_done) on_done();
    } catch (...) {
      errors[i] = std::current_exception();  // rethrown below by task order, as before
    }
  });
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

}  // namespace cdcsynth
