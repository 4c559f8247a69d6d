#pragma once
// The set one bound is maximised over, in normalised coordinates z for the optimisers:
//   z_t in [0, 1] over one held-sample cell of t, z_e = e / scale_e, z_e' = e' / scale_e',
//   z_s = s / gamma, z_rel = relative error / bound, z_payload in [0, 1] over the range,
// box bounds [-1, 1] (or [0, 1]) on every z, plus "balls" (groups of z whose squared sum
// is <= 1) for the 2-norm sets of (37)-(38). The infinity-norm sets of (57)-(59) are boxes.
// Only the variables a bound depends on are free (M does not depend on e' and s).
#include <vector>

#include "cdcsynth/analysis/bounds.hpp"
#include "cdcsynth/analysis/lemma.hpp"
#include "disturbance_evaluator.hpp"
#include "objective.hpp"

namespace cdcsynth {

struct SearchSpace : NormalisedSet {
  SearchSpace(const DisturbanceProblem& problem, const Neighbourhood& nb, double gamma, BoundKind kind);

  const DisturbanceProblem* pr;
  BoundKind kind;
  bool needs_n = true;    // N, N_inf: e', s matter
  bool infinity = false;  // boxes (57)-(59)
  bool e_torus = false;   // the set covers every configuration: e ranges over [-pi, pi]^n
  VecN scale_e, scale_edot;
  double gamma = 0;
  std::vector<int> full_index;           // z index -> index in the full layout x (SearchLayout)
  std::vector<int> box_free;             // z indices that are not in a ball (t excluded)

  /// Number of uniforms the sampling map consumes.
  int cube_dimension() const;
  /// Sampling map: u in [0,1)^cube_dimension -> x (full layout), t over the whole span.
  /// Half of each ball's samples lie on its sphere and half of each box coordinate's on a face,
  /// where the maxima of these bounds tend to be.
  void from_cube(const double* u, double* x) const;
  /// z -> x with t in [t_lo, t_hi] (one held-sample cell); fixed variables are zero.
  void to_full(const double* z, double t_lo, double t_hi, double* x) const;
  void to_z(const double* x, double t_lo, double t_hi, double* z) const;
  double value(const DisturbanceValue& v) const;
};

/// One bound over the whole span as a function of the sampling cube (from_cube), for the
/// quasi-random stage: u -> x -> (34)-(35) at the held sample of t -> the bound's norm.
class SpanObjective final : public CubeObjective {
 public:
  SpanObjective(const SearchSpace& space, DisturbanceEvaluator& evaluator)
      : space_(space), ev_(evaluator), x_(space.pr->dimension()) {}
  int cube_dimension() const override { return space_.cube_dimension(); }
  double value_at(const double* u) override {
    space_.from_cube(u, x_.data());
    return space_.value(ev_.evaluate(x_.data(), -1, space_.needs_n, space_.kind == BoundKind::M));
  }

 private:
  const SearchSpace& space_;
  DisturbanceEvaluator& ev_;
  std::vector<double> x_;
};

/// One bound over the cell of held sample `sample` (t in [k T_beta, (k+1) T_beta], cut at
/// the trajectory's end) as an Objective of z: z -> x -> (34)-(35) -> the bound's norm.
class CellObjective final : public Objective {
 public:
  CellObjective(const SearchSpace& space, DisturbanceEvaluator& evaluator, int sample);
  const NormalisedSet& set() const override { return space_; }
  double value(const double* z) override;
  /// The cell's z of a full-layout point (projected into the set), and back.
  std::vector<double> z_of(const std::vector<double>& x) const;
  std::vector<double> x_of(const std::vector<double>& z) const;

 private:
  const SearchSpace& space_;
  DisturbanceEvaluator& ev_;
  int sample_;
  double t_lo_, t_hi_;
  std::vector<double> x_;
};

}  // namespace cdcsynth
