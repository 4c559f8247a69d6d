#pragma once
// The disturbance n of (34), corrected (notes.md: the second bracket is q''bar_d - q''_d),
// and delta D of (35), as functions of (t, e, e', s, relative parameter errors, payload),
// with the feedforward terms sampled and held every T_beta:
//   n  = dD [q''bar_d - K_v e' - K_p e - k_s s] + [q''bar_d - q''_d] + D^-1 [h^_d - h]   (34)
//   dD = D^-1 D^_d - I                                                                  (35)
// D, h belong to the true plant (perturbed parameters, payload) at q = q_d + e,
// q' = q'_d + e'; D^_d = D^(qbar_d), h^_d = h^(qbar_d, q'bar_d) to the controller's model.
// The evaluator of (34)-(35) at a point is internal (src/analysis/disturbance_evaluator.hpp).
#include <array>
#include <memory>
#include <vector>

#include "cdcsynth/control/trajectory.hpp"
#include "cdcsynth/dynamics/model.hpp"
#include "cdcsynth/model/run_inputs.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {

constexpr int kMaxParameters = 6 * kMaxDof;  // mass, length, inertia, armature, viscous, Coulomb

/// Where each variable of a point lies in the flat vector x over which every bound is
/// maximised (the "full layout"): x = [t, e (n), e' (n), s (n), relative errors (p), payload].
/// Everything that reads or writes x finds its variables here, never by offset arithmetic.
struct SearchLayout {
  enum class Group { Time, E, Edot, S, Relative, Payload };
  struct Slot {
    Group group;
    int k;  // position inside the group: the joint, or the uncertain parameter
  };
  int n = 0, p = 0;  // joints, uncertain parameters

  static constexpr int time() { return 0; }   // s
  int e() const { return 1; }                 // rad, n entries
  int edot() const { return 1 + n; }          // rad/s, n entries
  int s() const { return 1 + 2 * n; }         // rad/s, n entries
  int relative() const { return 1 + 3 * n; }  // 1, p entries in the uncertainty set's order
  int payload() const { return 1 + 3 * n + p; }  // kg
  int size() const { return 2 + 3 * n + p; }
  /// The group index i belongs to and its position there (0 <= i < size()).
  Slot at(int i) const;
};

/// Everything the evaluation needs, fixed for one (spec, gains, T_beta, payload range).
/// Variables x: SearchLayout.
struct DisturbanceProblem {
  int n = 0, p = 0;
  double tbeta = 0.01, duration = 0;  // s; tbeta = period.seconds
  // T_beta as the controllers declare it (ControllerTiming::feedforward): a whole number of
  // T_alpha ticks. The held sample at time t follows the controllers' schedule (run_tick).
  TickPeriod period;
  double talpha = 0.001;  // s
  VecN kv, kp;
  double ks = 0;
  UncertaintySet uncertainty;  // parameters and payload range
  Model model;                 // the controller's model (nominal, no payload)
  std::shared_ptr<const Trajectory> trajectory;
  TrajectorySpec trajectory_spec;  // the same profile, for its interval enclosure (certify)
  // The held feedforward samples k = 0..K-1 at t = sample_time(k) = k T_beta.
  std::vector<VecN> qbar, qdbar, qddbar, hhat;
  std::vector<MatN> Dhat;
  // The nominal description's numbers the perturbation scales (see perturbed()).
  std::array<double, kMaxDof> mass{};
  std::array<Vec3, kMaxDof> com, placement_p;
  std::array<Mat3, kMaxDof> inertia_com;
  Vec3 tool_p = Vec3::Zero();
  Mat3 tool_R = Mat3::Identity();
  std::array<double, kMaxDof> armature{}, viscous{}, coulomb{};  // the drive train's nominal

  SearchLayout layout() const { return {n, p}; }
  int dimension() const { return layout().size(); }
  /// The sample the controller holds at time t: the last T_beta event at or before the tick
  /// floor(t / T_alpha), in whole ticks as run_tick counts them; clamped to 0..samples()-1.
  int sample_index(double t) const;
  double sample_time(int k) const { return k * period.seconds; }
  int samples() const { return static_cast<int>(qbar.size()); }
};

/// Builds the problem from what it uses: the controller's model of the robot, the set the
/// true plant lies in, the desired trajectory, the gains of the run it is for, T_beta and
/// T_alpha (s). Throws InputError when T_beta is not positive or not a whole number of
/// T_alpha ticks.
DisturbanceProblem make_disturbance_problem(const RobotDescription& robot, const UncertaintySet& uncertainty,
                                            const TrajectorySpec& trajectory, const ProposedGains& gains,
                                            double tbeta, double talpha);
/// The same with the run's robot, uncertainty set, trajectory and sampling.talpha.
DisturbanceProblem make_disturbance_problem(const RunInputs& run, const ProposedGains& gains,
                                            double tbeta);

}  // namespace cdcsynth
