#pragma once
// What the maximisers see. The local ones (local_search.hpp): a function of normalised
// coordinates z over a set made of boxes [z_lower_j, 1] on every z_j and "balls" (groups of z
// whose squared sum is <= 1). The quasi-random sampling (quasi_random.hpp): a function of a
// point u of the unit cube. Neither knows the disturbance, the trajectory or the layout.
#include <vector>

namespace cdcsynth {

struct NormalisedSet {
  std::vector<double> z_lower;          // 0 or -1 (the upper bound is always 1)
  std::vector<std::vector<int>> balls;  // groups of z indices with sum z^2 <= 1
  int free() const { return static_cast<int>(z_lower.size()); }  // the dimension of z

  /// Clamps z into the boxes and scales each ball's group back onto its sphere if outside.
  void project(double* z) const;
  /// Inside every box and every ball.
  bool feasible(const double* z) const;
};

class Objective {
 public:
  virtual ~Objective() = default;
  virtual const NormalisedSet& set() const = 0;
  /// The value at z (the optimisers also probe points just outside the set); NaN when the
  /// function has no number there.
  virtual double value(const double* z) = 0;
};

/// A function of u in [0, 1)^cube_dimension(), for quasi-random sampling.
class CubeObjective {
 public:
  virtual ~CubeObjective() = default;
  virtual int cube_dimension() const = 0;
  /// The value at u; NaN when the function has no number there.
  virtual double value_at(const double* u) = 0;
};

}  // namespace cdcsynth
