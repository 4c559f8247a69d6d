#pragma once
// A robot spec file (YAML; every field is documented in docs/spec.md): the robot, its
// uncertainty set, the true plant of the simulation scenario, the desired trajectory,
// the controllers' gains and the sampling times.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/model/robot.hpp"
#include "cdcsynth/model/run_inputs.hpp"
#include "cdcsynth/model/urdf.hpp"

namespace cdcsynth {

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

/// What the lower layers (control, sim, codegen, analysis) read of a spec: the one place a
/// Spec becomes their typed input. The result points into `spec` (robot, uncertainty set),
/// so the spec must outlive it; a temporary spec is refused at compile time.
RunInputs run_inputs(const Spec& spec);
RunInputs run_inputs(const Spec&& spec) = delete;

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
