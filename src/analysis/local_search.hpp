#pragma once
// Local refinement of a maximum from a starting point: NLopt BOBYQA (derivative-free,
// bounded) when the set is a box, Ipopt (interior point, finite-difference gradients,
// limited-memory Hessian) when it has ball constraints. Both see only an Objective
// (objective.hpp): a value at a point z of a normalised set. The returned point is feasible.
#include <vector>

#include "objective.hpp"

namespace cdcsynth {

struct LocalSearchResult {
  std::vector<double> z;  // the best feasible point seen; empty when none had a number
  double value = -1;      // its value (-1 with no point)
  long evaluations = 0;
};

enum class LocalMethod {
  Bobyqa,  // NLopt BOBYQA; a ball is reached through the radial map w -> w ||w||_inf / ||w||_2
           // of the cube onto the ball (a bijection), so the problem stays box-constrained
  Ipopt,   // Ipopt on the exact ball constraints (serialised by the global Ipopt mutex)
};

/// Maximises f from z0 (inside f.set()) with at most max_evals evaluations of f.
LocalSearchResult refine_locally(Objective& f, const std::vector<double>& z0, long max_evals, LocalMethod method);

}  // namespace cdcsynth
