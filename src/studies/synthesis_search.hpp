#pragma once
// Internal to the synthesis (src/analysis/synthesis*.cpp): the outer search state.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/studies/synthesis.hpp"

namespace cdcsynth::synth {


/// v rounded to `digits` significant digits: direction > 0 up, < 0 down, 0 nearest.
double round_sig(double v, int digits, int direction);

/// Every sign pattern of the uncertainty set (a seeded subset of 128 above 128 patterns)
/// at the payload range's two ends.
std::vector<PlantPoint> uncertainty_corners(const Spec& spec);

/// The position of result r in every array of the four results (result_infos() order).
inline size_t index(Result r) { return static_cast<size_t>(r); }

using RawBounds = std::array<double, 4>;  // N, M, N_inf, M_inf at one T_beta: indexed by BoundKind
inline double& at(RawBounds& r, BoundKind k) { return r[static_cast<size_t>(k)]; }
inline double at(const RawBounds& r, BoundKind k) { return r[static_cast<size_t>(k)]; }

/// The outer variables of one candidate (stretch: where Delta sits in its admissible range).
struct Outer {
  double kv = 0, kp = 0, ks = 0, gamma = 0, stretch = 0;
  // --per-joint-gains: K_v,i = kv x kv_scale_i, K_p,i = kp x kp_scale_i (empty: all 1).
  VecN kv_scale, kp_scale;
};

struct Evaluation {
  Outer x;
  ProposedGains gains;  // with the inner choice of Delta, k_o
  std::vector<RawBounds> raw;
  std::optional<Result> result;  // the best result at these gains (none: no allowed one)
  InnerChoice choice;
  double objective = INFINITY, violation = INFINITY;
  std::string blocking;
  bool torque_checked = false;
  double torque_ratio = 0, torque_peak = 0;  // max tau_i/limit_i; max |tau_i|, N m
  std::string torque_note;
  bool feasible() const { return violation <= 1e-12 && result.has_value(); }
};

class Searcher {
 public:
  Searcher(const Spec& spec, const SynthesisOptions& options);

  /// Halton design (when asked) and COBYLA from `start` (unit-cube coordinates).
  void search(const std::vector<double>& start, bool with_design);
  /// From now on the coordinates are the per-joint scales of K_v, K_p (log onto [1/4, 4])
  /// about `base` (its scalar gains fixed); searching from base's scales (1) keeps the best
  /// so far, so the result is at least as good as the scalar one.
  void per_joint_about(const Outer& base);
  bool per_joint() const { return per_joint_; }
  const std::optional<Evaluation>& best() const { return best_; }
  void forget_best() { best_.reset(); }

  Outer decode(const std::vector<double>& u) const;
  std::vector<double> encode(const Outer& x) const;
  ProposedGains gains_at(const Outer& x) const;
  int dims() const;
  const std::vector<Gain>& outer() const { return outer_; }

  const std::vector<RawBounds>& bounds_for(const ProposedGains& g, long budget);
  Evaluation assess(const Outer& x, const std::vector<RawBounds>& raw, bool simulate);
  InnerProblem inner_problem(Result result, const ProposedGains& g, double stretch) const;
  std::array<ResultBounds, 4> result_bounds(const std::vector<RawBounds>& raw) const;
  void check_torque(Evaluation& e, const std::vector<int>& which);
  static bool better(const Evaluation& a, const Evaluation& b);

  void restrict_result(std::optional<Result> r) { only_result_ = r; }  // none: every allowed result
  void set_inflation(double n, double m) { inflation_N_ = n, inflation_M_ = m; }
  double inflation_N() const { return inflation_N_; }
  double inflation_M() const { return inflation_M_; }
  const std::vector<double>& tbeta() const { return tbeta_; }
  const std::vector<PlantPoint>& corners() const { return corners_; }
  std::vector<int>& active_corners() { return active_; }
  const std::vector<double>& corner_ratio() const { return corner_ratio_; }
  long candidates() const { return candidates_; }
  long bound_evaluations() const { return bound_evaluations_; }
  bool allowed(Result r) const { return allowed_[index(r)]; }

 private:
  Evaluation evaluate(const std::vector<double>& u, const std::string& stage);
  // --per-joint-gains (synthesis_per_joint.cpp): the unit-cube coordinates of the scales,
  // and the scales applied to a gain set (clamped to the gain's --range).
  Outer decode_per_joint(const std::vector<double>& u) const;
  std::vector<double> encode_per_joint(const Outer& x) const;
  void apply_scales(ProposedGains& g, const Outer& x) const;
  void choose_active_corners(Evaluation& probe);
  const LemmaConstants& lemma_for(const VecN& kv, const VecN& kp) const;
  double analysis_objective(Result result, const ProposedGains& g, const InnerChoice& c) const;
  bool encode_matches(const Evaluation& e, const std::vector<double>& u) const;
  std::string progress_line(const std::string& stage, const Evaluation& e) const;

  const Spec& spec_;
  const RunInputs run_;  // run_inputs(spec_), for the analysis and the simulations
  const SynthesisOptions& o_;
  std::vector<double> tbeta_;
  std::array<bool, 4> allowed_{};
  std::vector<Gain> outer_;  // varied, among kv, kp, ks, gamma
  bool stretch_ = false;
  // Keyed by every entry of K_v and K_p (per-joint gains differ below the largest entry).
  std::map<std::vector<double>, std::vector<RawBounds>> cache_;
  mutable std::map<std::vector<double>, LemmaConstants> lemmas_;
  bool per_joint_ = false;
  Outer base_;        // per_joint_: the scalar gains the scales multiply
  int joint_dims_ = 0;  // per_joint_: n for each of K_v, K_p that is varied
  double inflation_N_ = 1, inflation_M_ = 1;
  std::optional<Result> only_result_;
  std::vector<PlantPoint> corners_;
  std::vector<int> active_;
  std::vector<double> corner_ratio_;
  std::optional<Evaluation> best_;
  long candidates_ = 0, bound_evaluations_ = 0;
};

}  // namespace cdcsynth::synth
