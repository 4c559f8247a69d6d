#pragma once
// A robot spec file (YAML; every field is documented in docs/spec.md): the robot, its
// uncertainty set, the true plant of the simulation scenario, the desired trajectory,
// the controllers' gains and the sampling times.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/model/robot.hpp"
#include "cdcsynth/model/urdf.hpp"

namespace cdcsynth {

struct TrajectorySpec {
  std::string type = "cycloidal";  // cycloidal | quintic | csv
  VecN q_init;                     // rad
  VecN q_final;                    // rad
  double duration = 2.0;           // s
  std::string file;                // csv: absolute path of (t, q_d) rows
};

/// Computed-torque method: tau = D^(q)(q''_d - Kv e' - Kp e) + h^(q, q').
struct CtmSpec {
  VecN kp, kv;            // 1/s^2, 1/s (diagonal gains)
  double tgamma = 0.01;   // s, time the model computation takes
  std::string timing = "paper";  // paper | delay (see docs/simulation.md)
};

/// Gains of the proposed controllers, (4) and (29)-(32), (53).
struct ProposedGains {
  VecN kv, kp;         // K_v (1/s) and K_p (1/s^2) of the sliding surface (4), diagonal
  double ks = 100.0;   // 1/s
  double ko = 10.0;    // rad/s^2 (k_o multiplies a dimensionless saturation)
  double gamma = 0.1;  // rad/s, the bound on ||s|| to certify
  double delta = 0.01; // rad/s, boundary-layer width
};

struct SamplingSpec {
  double talpha = 1e-3;              // s, feedback period
  std::vector<double> tbeta{0.01};   // s, feedforward periods (multiples of talpha)
  int substeps = 10;                 // RK4 steps per talpha
};

struct AnalysisSpec {
  unsigned seed = 1;
  long budget = 20000;                 // evaluations per bound
  std::optional<double> kappa;         // 1/s; unset = chosen to minimise epsilon
  double rho = 0.0;                    // the "small positive rho" of (39), (60), 1/s
};

struct Spec {
  std::string path;   // as given
  std::string name;
  RobotDescription robot;       // the controller's model, without payload
  UncertaintySet uncertainty;
  PlantPoint true_plant;        // relative errors of the simulated plant (payload unset)
  std::vector<double> payloads{0.0};  // kg, payloads to simulate
  std::vector<std::string> controllers;
  TrajectorySpec trajectory;
  CtmSpec ctm;
  ProposedGains gains;
  SamplingSpec sampling;
  AnalysisSpec analysis;
  std::optional<VecN> initial_q, initial_qd;  // unset = start on the trajectory
  int dof() const { return robot.dof(); }
};

/// Loads and validates a spec. Throws InputError `FILE:LINE: field: what is wrong` on any
/// missing field, unknown key, wrong type, wrong vector length or physically invalid value.
Spec load_spec(const std::string& path);

/// The uncertain parameters a description has, given per-body relative bounds
/// (rows: bodies; columns: mass, length, inertia, armature, viscous, coulomb). A parameter
/// is kept only when its bound is positive and it changes the dynamics (a non-zero value).
std::vector<UncertainParameter> active_parameters(const RobotDescription& robot,
                                                  const std::vector<std::array<double, 6>>& bounds);

}  // namespace cdcsynth

namespace cdcsynth {

/// The plant a command-line `--plant` names: "nominal" (the spec's parameters),
/// "true" (the spec's true_plant point), or "corner:+-+..." (one sign per uncertain
/// parameter); `payload` (kg) is added at the tool frame. Throws InputError otherwise.
RobotDescription plant_description(const Spec& spec, const std::string& which, double payload);

}  // namespace cdcsynth
