#pragma once
// The disturbance n of (34), corrected (notes.md: the second bracket is q''bar_d - q''_d),
// and delta D of (35), as functions of (t, e, e', s, relative parameter errors, payload),
// with the feedforward terms sampled and held every T_beta:
//   n  = dD [q''bar_d - K_v e' - K_p e - k_s s] + [q''bar_d - q''_d] + D^-1 [h^_d - h]   (34)
//   dD = D^-1 D^_d - I                                                                  (35)
// D, h belong to the true plant (perturbed parameters, payload) at q = q_d + e,
// q' = q'_d + e'; D^_d = D^(qbar_d), h^_d = h^(qbar_d, q'bar_d) to the controller's model.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <memory>
#include <vector>

#include "cdcsynth/control/trajectory.hpp"
#include "cdcsynth/dynamics/model.hpp"
#include "cdcsynth/model/spec.hpp"

namespace cdcsynth {

constexpr int kMaxParameters = 6 * kMaxDof;  // mass, length, inertia, armature, viscous, Coulomb

/// Everything the evaluation needs, fixed for one (spec, gains, T_beta, payload range).
/// Variables x (the full layout): [t, e (n), e' (n), s (n), relative errors (p), payload].
struct DisturbanceProblem {
  int n = 0, p = 0;
  double tbeta = 0.01, duration = 0;
  VecN kv, kp;
  double ks = 0;
  UncertaintySet uncertainty;  // parameters and payload range
  Model model;                 // the controller's model (nominal, no payload)
  std::shared_ptr<const Trajectory> trajectory;
  TrajectorySpec trajectory_spec;  // the same profile, for its interval enclosure (certify)
  // The held feedforward samples k = 0..K-1 at t = k T_beta.
  std::vector<VecN> qbar, qdbar, qddbar, hhat;
  std::vector<MatN> Dhat;
  // The nominal description's numbers the perturbation scales (see perturbed()).
  std::array<double, kMaxDof> mass{};
  std::array<Vec3, kMaxDof> com, placement_p;
  std::array<Mat3, kMaxDof> inertia_com;
  Vec3 tool_p = Vec3::Zero();
  Mat3 tool_R = Mat3::Identity();
  std::array<double, kMaxDof> armature{}, viscous{}, coulomb{};  // the drive train's nominal

  int dimension() const { return 3 * n + p + 2; }
  int sample_index(double t) const;  // k with t in [k T_beta, (k+1) T_beta), clamped
  int samples() const { return static_cast<int>(qbar.size()); }
};

/// Builds the problem; throws InputError when T_beta is not positive.
DisturbanceProblem make_disturbance_problem(const Spec& spec, const ProposedGains& gains,
                                            double tbeta);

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
  /// `need_n` = false skips n (and h), for the M bounds.
  const DisturbanceValue& evaluate(const double* x, int sample = -1, bool need_n = true);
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
