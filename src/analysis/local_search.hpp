#pragma once
// Local refinement of one bound from a starting point: NLopt BOBYQA (derivative-free,
// bounded) when the set is a box, Ipopt (interior point, finite-difference gradients,
// limited-memory Hessian) when it has ball constraints. The returned point is feasible.
#include <vector>

#include "search_space.hpp"

namespace cdcsynth {

struct LocalSearchResult {
  std::vector<double> x;  // full layout
  double value = 0;
  long evaluations = 0;
};

enum class LocalMethod {
  Bobyqa,  // NLopt BOBYQA; a ball is reached through the radial map w -> w ||w||_inf / ||w||_2
           // of the cube onto the ball (a bijection), so the problem stays box-constrained
  Ipopt,   // Ipopt on the exact ball constraints (serialised by the global Ipopt mutex)
};

/// Maximises space.value over the cell of held sample `sample` (t in [t_lo, t_hi]) from
/// the full-layout point x0, with at most max_evals evaluations.
LocalSearchResult refine_locally(const SearchSpace& space, DisturbanceEvaluator& evaluator,
                                 const std::vector<double>& x0, int sample, long max_evals,
                                 LocalMethod method);

}  // namespace cdcsynth
