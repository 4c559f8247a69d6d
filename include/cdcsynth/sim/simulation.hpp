#pragma once
// Closed-loop multi-rate simulation: the continuous plant (sim/plant.hpp) and one discrete
// controller (control/controllers.hpp), sampled at t_k = k T_alpha, k = 0..K, K T_alpha =
// the trajectory's duration. At each tick the controller gets the measurement and returns
// the torque held until the next tick; the metrics see the measured error and that torque.
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/control/controllers.hpp"
#include "cdcsynth/model/run_inputs.hpp"
#include "cdcsynth/sim/plant.hpp"

namespace cdcsynth {

/// One simulation: a controller, a payload, T_beta (none for CTM), a point of the
/// uncertainty set (relative errors; empty = none).
struct SimulationCase {
  std::string controller;
  double payload_kg = 0.0;
  std::optional<double> tbeta_s;
  std::vector<double> relative;        // the plant's parameter errors
  bool interpolate_feedforward = false;
  PlantEngine engine = PlantEngine::kernel;  // generic: the reference engine (tests, benches)
  /// Clip each commanded torque to the joint's torque limit before it reaches the plant
  /// (joints without a limit are never clipped); false: apply the command as computed.
  bool saturate = true;
  std::optional<ProposedGains> gains;  // the proposed controllers' gains; unset: the run's
  /// Non-empty: run the C code exported into this folder (sim/exported.hpp, `simulate
  /// --controller exported:DIR`) in place of the built-in `controller` it was exported from.
  std::string exported_dir;
};

/// Metrics over the samples k = 0..K (both ends included). Torques are the controller's
/// commands (before saturation). Per joint, then summed over the
/// joints: max |e_i| and rms(e_i) = sqrt(mean of e_i^2) in degrees, the same of tau_i in
/// N m. Norms are Euclidean unless named _inf.
struct RunMetrics {
  double theta_max_deg = 0, theta_rms_deg = 0;
  double tau_max_Nm = 0, tau_rms_Nm = 0;
  double s_max = 0;            // max_k ||s(t_k)||, rad/s (s of (74)-(75) with the proposed gains)
  double s_max_inf = 0;        // max_k ||s(t_k)||_inf, rad/s
  double x_err_max = 0;        // max_k ||x - x_d||, x = [q; q'] (rad and rad/s mixed, as in (16))
  double e_max_inf = 0;        // max_k ||e||_inf, rad
  double edot_max_inf = 0;     // max_k ||e'||_inf, rad/s
  double tau_variation_Nm = 0; // sum_k sum_i |tau_i(k) - tau_i(k-1)|: chattering measure
  std::vector<double> tau_max_per_joint;  // N m, to compare with torque limits
  /// Per joint, the fraction of ticks whose commanded torque exceeded the torque limit
  /// (clipped to it when the case saturates); 0 for joints without a limit.
  std::vector<double> saturated_fraction;
  std::vector<double> qd_max_per_joint;        // rad/s, max_k |q'_i(t_k)|
  /// Per joint, the fraction of ticks with |q'_i| above the velocity limit (0 without one).
  std::vector<double> velocity_exceeded_fraction;
  long samples = 0;            // K + 1
};

/// Everything a tick exposes, for recorders and checkers.
struct SampleView {
  long k;
  double t;
  const Measurement& y;
  const TrajectoryPoint& desired;
  const VecN& e;
  const VecN& edot;
  const VecN& s;
  const VecN& tau;
};

class SampleObserver {
 public:
  virtual ~SampleObserver() = default;
  virtual void on_sample(const SampleView& v) = 0;
};

struct RunResult {
  SimulationCase c;
  RunMetrics metrics;
};

/// Runs one case of `run` (run_inputs(spec) for a spec's). The plant is the run's robot
/// perturbed by `c.relative` plus the payload; it starts on the trajectory (or at the run's
/// initial state). Throws
/// NumericalError naming the time and the joint when the run diverges (NaN, a joint past
/// its q limit, a singular inertia matrix), InputError when a period is not a multiple of
/// T_alpha.
RunResult simulate(const RunInputs& run, const SimulationCase& c, SampleObserver* observer = nullptr);

/// Runs every case on `threads` threads (runs are independent: each builds its own plant,
/// model and controller) and returns the results in the order of `cases`, whatever the
/// thread count. The first failure (in case order) is rethrown.
std::vector<RunResult> simulate_all(const RunInputs& run, const std::vector<SimulationCase>& cases,
                                    int threads = 2);

/// The runs `cdcsynth simulate SPEC` makes: every controller of the run (ctm, theorem1,
/// theorem2 when it lists none), at every T_beta (CTM once), at every payload, with the
/// run's true_plant errors. Empty filters keep everything.
std::vector<SimulationCase> table_cases(const RunInputs& run, const std::vector<std::string>& controllers,
                                        const std::vector<double>& payloads,
                                        const std::vector<double>& tbetas);

/// The discrete boundary-layer gain (k_s + k_o / Delta) T_alpha of notes.md: near or above
/// 2 the sampled loop chatters or loses stability although the continuous theorem holds.
struct SamplingFlag {
  double gain_times_talpha = 0;
  std::string level;    // "ok" (< 1), "overshoot" (1..1.5: s alternates sign each tick),
                        // "near 2" (1.5..2), "above 2"
  std::string message;  // one sentence for the output
};
SamplingFlag sampling_flag(const ProposedGains& gains, double talpha);

}  // namespace cdcsynth
