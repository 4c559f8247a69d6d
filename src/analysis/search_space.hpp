#pragma once
// The set one bound is maximised over, in normalised coordinates z for the optimisers:
//   z_t in [0, 1] over one held-sample cell of t, z_e = e / scale_e, z_e' = e' / scale_e',
//   z_s = s / gamma, z_rel = relative error / bound, z_payload in [0, 1] over the range,
// box bounds [-1, 1] (or [0, 1]) on every z, plus "balls" (groups of z whose squared sum
// is <= 1) for the 2-norm sets of (37)-(38). The infinity-norm sets of (57)-(59) are boxes.
// Only the variables a bound depends on are free (M does not depend on e' and s).
#include <vector>

#include "cdcsynth/analysis/bounds.hpp"
#include "cdcsynth/analysis/disturbance.hpp"
#include "cdcsynth/analysis/lemma.hpp"

namespace cdcsynth {

struct SearchSpace {
  SearchSpace(const DisturbanceProblem& problem, const Neighbourhood& nb, double gamma, BoundKind kind);

  const DisturbanceProblem* pr;
  BoundKind kind;
  bool needs_n = true;    // N, N_inf: e', s matter
  bool infinity = false;  // boxes (57)-(59)
  bool e_torus = false;   // the set covers every configuration: e ranges over [-pi, pi]^n
  VecN scale_e, scale_edot;
  double gamma = 0;
  std::vector<int> full_index;           // z index -> index in the full layout x
  std::vector<double> z_lower;           // 0 or -1 (upper is always 1)
  std::vector<std::vector<int>> balls;   // groups of z indices with sum z^2 <= 1
  std::vector<int> box_free;             // z indices that are not in a ball (t excluded)
  int free() const { return static_cast<int>(full_index.size()); }

  /// Number of uniforms the sampling map consumes.
  int cube_dimension() const;
  /// Sampling map: u in [0,1)^cube_dimension -> x (full layout), t over the whole span.
  /// Half of each ball's samples lie on its sphere and half of each box coordinate's on a face,
  /// where the maxima of these bounds tend to be.
  void from_cube(const double* u, double* x) const;
  /// z -> x with t in [t_lo, t_hi] (one held-sample cell); fixed variables are zero.
  void to_full(const double* z, double t_lo, double t_hi, double* x) const;
  void to_z(const double* x, double t_lo, double t_hi, double* z) const;
  /// Clamps z into the boxes and scales each ball's group back onto its sphere if outside.
  void project(double* z) const;
  /// max over balls of sum z^2 (<= 1 feasible) and the box check.
  bool feasible(const double* z) const;
  double value(const DisturbanceValue& v) const;
};

}  // namespace cdcsynth
