#pragma once
// The spec's robot sections beyond the links (docs/spec.md): which part of a URDF is the
// arm (robot.tip, robot.locked), the drive train, the payload as a body, and the joint
// limits checked at input. Private to src/model; used by spec.cpp.
#include "cdcsynth/model/spec.hpp"
#include "yaml_reader.hpp"

namespace cdcsynth::spec_detail {

UrdfOptions read_urdf_options(const yaml::Field& robot);
void read_drive_train(const yaml::Field& f, RobotDescription& robot);
void read_payload(const yaml::Field& p, UncertaintySet& set);
void check_limits_at_input(const yaml::Field& root, const Spec& s);
/// q'_d of the trajectory (and initial_state.qd) within each joint's velocity limit; called
/// by check_limits_at_input.
void check_velocity_limits_at_input(const yaml::Field& root, const Spec& s);
/// A warning on stderr for each payload to simulate outside uncertainty.payload: those
/// runs test a plant no analysis covered.
void warn_payloads_outside_set(const yaml::Field& payloads, const Spec& s);

}  // namespace cdcsynth::spec_detail
