#pragma once
// The controllers of paper.md as discrete-time systems (Drake-style: the plant is
// continuous, each controller declares its own periods, run_tick() runs them as events, and
// the controller is asked for a torque at its feedback instants t_k = k T_alpha; a
// zero-order hold applies that torque on [t_k, t_{k+1})). Every period is a whole number of feedback ticks, so no event
// depends on floating-point accumulation of time.
//
//   ctm                (28) computed torque, the model computation taking T_gamma
//   theorem1           (29)-(32)  feedforward at T_beta, feedback (32) at T_alpha
//   theorem2           (29)-(31), (53)-(55)  per-joint saturation
//   theorem1-combined  (46)-(47) with the notes.md erratum (q''_d, k_s s)
//   theorem2-combined  (67)-(68)
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/control/trajectory.hpp"
#include "cdcsynth/dynamics/model.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/run_inputs.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {

/// The periods a controller declares. The controller never counts ticks itself: run_tick()
/// (the simulation loop, and anything else that drives a controller) turns these periods
/// into events, the way Drake's DeclarePeriodicDiscreteUpdateEvent does.
struct ControllerTiming {
  double feedback_period = 1e-3;          // T_alpha, s: feedback() at every tick
  std::optional<TickPeriod> feedforward;  // T_beta: latch_feedforward(j) at ticks j * T_beta/T_alpha, (29)-(31)
  std::optional<TickPeriod> computation;  // T_gamma: start_computation(k, y) at its multiples (CTM, paper timing)
};

/// What the controller sees at t_k: the sampled joint positions and velocities.
struct Measurement {
  VecN q, qd;  // rad, rad/s
};

class DiscreteController {
 public:
  virtual ~DiscreteController() = default;
  /// The declared periods (fixed when the controller is made).
  virtual const ControllerTiming& timing() const = 0;
  /// The T_beta event j: latch the feedforward of the desired trajectory at t = j T_beta.
  virtual void latch_feedforward(long /*j*/) {}
  /// The T_gamma event at tick k: a model computation starts from the measurement y.
  virtual void start_computation(long /*k*/, const Measurement& /*y*/) {}
  /// Every tick k = 0, 1, 2, ... in order, after the events due at k: the torque (N m) the
  /// zero-order hold applies on [t_k, t_{k+1}), from the measurement and the desired
  /// trajectory at t_k = k T_alpha.
  virtual const VecN& feedback(long k, const Measurement& y, const TrajectoryPoint& desired) = 0;
  /// Back to the state before tick 0 (integral reset, hold buffers cleared).
  virtual void reset() = 0;
  virtual const std::string& name() const = 0;
};

/// Runs tick k of the controller's declared schedule: the T_beta and T_gamma events due at
/// k (in that order), then the feedback. Returns the torque on [t_k, t_{k+1}), N m.
const VecN& run_tick(DiscreteController& controller, long k, const Measurement& y,
                     const TrajectoryPoint& desired);

/// The sliding vector (4) in the sampled form (74)-(75):
///   int(0) = 0,  int(k) = int(k-1) + T_alpha K_p e(k)  (k >= 1),
///   s(k) = e'(k) + K_v e(k) + int(k).
/// The integral is accumulated at tick k with the error measured at tick k, before s(k)
/// is formed (a right-endpoint rectangle rule); int(0) = 0 regardless of e(0).
class SlidingSurface {
 public:
  SlidingSurface(const VecN& kv, const VecN& kp, double talpha);
  void reset();
  const VecN& update(long k, const VecN& e, const VecN& edot);
  const VecN& value() const { return s_; }

 private:
  VecN kv_, kp_tilde_, integral_, s_;
};

/// (32) uses s / (||s|| + Delta); (54) uses s_i / (|s_i| + Delta) per joint.
enum class Saturation { VectorNorm, PerJoint };
/// (29)-(31): model terms at the sampled desired trajectory; (46)/(67): at the measurement.
enum class ModelPlacement { SampledDesired, Measured };
enum class CtmTiming { Paper, Delay };

struct ProposedOptions {
  Saturation saturation = Saturation::VectorNorm;
  ModelPlacement placement = ModelPlacement::SampledDesired;
  double talpha = 1e-3;              // s
  double tbeta = 1e-2;               // s, a multiple of talpha
  bool interpolate_feedforward = false;  // linear between T_beta samples instead of held
};

/// Builds the controller named `name` (the spec's controller names) for the run's model
/// (`*run.robot`: no parameter error, no payload - the controller never knows either) at the
/// run's T_alpha. `gains` configure the proposed controllers (CTM uses the run's `ctm` gains);
/// `tbeta` is required for the proposed controllers and ignored for CTM.
/// The trajectory must outlive the controller.
std::unique_ptr<DiscreteController> make_controller(const std::string& name, const RunInputs& run,
                                                    const ProposedGains& gains,
                                                    const Trajectory& trajectory,
                                                    std::optional<double> tbeta,
                                                    bool interpolate_feedforward = false);


/// Lower-level constructors (tests build controllers on hand-made models with these).
std::unique_ptr<DiscreteController> make_computed_torque(const Model& model, const CtmSpec& gains,
                                                         CtmTiming timing, double talpha,
                                                         const Trajectory& trajectory,
                                                         const std::string& name = "ctm");
std::unique_ptr<DiscreteController> make_proposed(const Model& model, const ProposedGains& gains,
                                                  const ProposedOptions& options,
                                                  const Trajectory& trajectory,
                                                  const std::string& name);

}  // namespace cdcsynth
