#pragma once
// What one closed-loop run, export or analysis reads (issue 10 section 3): the settings of a
// spec file by value and the robot and its uncertainty set by pointer, so that a study that
// tries other gains, another uncertainty set or another robot than the spec's (a synthesis
// candidate, the nominal point, the robot without its armature) changes those fields and
// copies no Spec. control, sim, codegen and analysis take this, never a Spec
// (model/spec.hpp: `run_inputs(spec)` builds it; tests/layering_test.cpp checks that those
// layers do not include spec.hpp).
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/model/robot.hpp"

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

struct RunInputs {
  std::string spec_path;  // the spec file it came from, as given (for results and messages)
  std::string name;       // the spec's name (generated files say what they were made for)
  const RobotDescription* robot = nullptr;      // the controller's model and the plant's nominal point
  const UncertaintySet* uncertainty = nullptr;  // the set the true plant lies in
  PlantPoint true_plant;               // relative errors of the simulated plant (payload unset)
  std::vector<double> payloads{0.0};   // kg, payloads to simulate
  std::vector<std::string> controllers;  // the study's controllers (empty: the default ones)
  TrajectorySpec trajectory;
  CtmSpec ctm;
  ProposedGains gains;                 // the run's gains of the proposed controllers
  SamplingSpec sampling;
  AnalysisSpec analysis;
  std::optional<VecN> initial_q, initial_qd;  // unset = start on the trajectory
  int dof() const { return robot->dof(); }
};

}  // namespace cdcsynth
