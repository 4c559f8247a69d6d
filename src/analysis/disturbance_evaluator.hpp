#pragma once
// The evaluation of (34)-(35) at one point x (SearchLayout) of a DisturbanceProblem: the
// analysis's hot path, internal to src/analysis/ (the bounds' objective, the certification's
// box centres, their tests).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "cdcsynth/analysis/disturbance.hpp"

namespace cdcsynth {

struct DisturbanceValue {
  VecN n;        // rad/s^2, (34)
  MatN dD;       // dimensionless, (35)
  double norm_n = 0, sum_n = 0;    // ||n||_2 (37), sum_i |n_i| (57)
  double norm_dD = 0, sum_dD = 0;  // ||dD||_2 (38), sum_ij |dD_ij| (58)
};

/// Evaluates (34)-(35) without touching the heap: the perturbed model, the dynamics
/// scratch and the factorisations live in the evaluator. One per thread.
class DisturbanceEvaluator {
 public:
  explicit DisturbanceEvaluator(const DisturbanceProblem& problem);
  /// x in the full layout; `sample` = -1: the held sample of t, otherwise that sample.
  /// `need_n` = false skips n (and h), for the M bounds. `need_norm_dD` = false skips the
  /// spectral norm ||dD||_2 (an eigenvalue problem, the costliest part after D and h: only
  /// the M bound reads it) and leaves norm_dD NaN.
  const DisturbanceValue& evaluate(const double* x, int sample = -1, bool need_n = true, bool need_norm_dD = true);
  long evaluations() const { return evaluations_; }
  /// The true plant at the relative errors and payload of x (for tests).
  const Model& plant() const { return plant_; }
  void set_plant(const double* relative, double payload);

 private:
  const DisturbanceProblem& pr_;
  Model plant_;
  Data data_;
  Eigen::LLT<MatN> llt_;
  Eigen::SelfAdjointEigenSolver<MatN> eig_;
  MatN D_, gram_;
  VecN h_, q_, qd_, v_;
  DisturbanceValue out_;
  long evaluations_ = 0;
};

}  // namespace cdcsynth
