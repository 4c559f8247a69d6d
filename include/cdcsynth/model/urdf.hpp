#pragma once
// URDF -> RobotDescription (docs/spec.md, "A URDF robot"). The file is used as published:
// the chain is the path from the URDF root to a tip link; fixed joints, locked joints and
// every link off that path are merged into the body they are attached to; what was merged
// is listed in RobotDescription::load_notes.
#include <string>
#include <vector>

#include "cdcsynth/model/robot.hpp"

namespace cdcsynth {

/// What the spec says about a URDF beyond its path; the lines are the spec's, for errors.
struct UrdfOptions {
  std::string spec_file;
  std::string tip;  // a link name; empty: the end of the only chain with movable joints
                    // (past its last movable joint, through fixed joints while unbranched)
  int tip_line = 0;
  struct Lock {
    std::string joint;
    double value = 0.0;  // rad (revolute, continuous) or m (prismatic)
    int line = 0;
  };
  std::vector<Lock> locked;
};

/// Loads a URDF file into a description (kinematics, inertias, limits, drive train).
/// Throws InputError naming `origin` (the spec file and line that referenced it) when the
/// file cannot be read or urdfdom refuses it, `URDF:LINE: element: what` for a value in
/// the file that is not physical (a NaN mass, an inertia that is not positive
/// semi-definite or breaks the triangle inequality, inverted limits, an unlocked mimic
/// joint), and the spec's line for a tip or locked joint that does not fit the file.
RobotDescription load_urdf(const std::string& urdf_path, const std::string& origin_file,
                           int origin_line, const UrdfOptions& options = {});

namespace urdf_detail {

/// What the loader needs from the XML that urdfdom does not keep: line numbers, raw
/// values (urdfdom drops an inertial whose mass does not parse) and Drake's actuator
/// extensions. Built and validated by read_urdf_xml (urdf_xml.cpp).
struct XmlLink {
  int line = 0, inertial_line = 0;
  Vec3 inertial_rpy = Vec3::Zero();  // rad, <inertial><origin rpy> as written (urdfdom keeps a quaternion)
};
struct XmlJoint {
  int line = 0, mimic_line = 0;
  Vec3 origin_rpy = Vec3::Zero();    // rad, <origin rpy> as written
  double rotor_inertia = 0.0, gear_ratio = 1.0;  // drake:rotor_inertia, drake:gear_ratio
  bool has_rotor = false;
};
struct XmlIndex {
  std::vector<std::pair<std::string, XmlLink>> links;
  std::vector<std::pair<std::string, XmlJoint>> joints;
  const XmlLink* link(const std::string& name) const;
  const XmlJoint* joint(const std::string& name) const;
};

/// Parses `text` (the URDF file `path`) and checks every mass, inertia, limit and
/// dynamics value; throws InputError(path, line, element, what) on the first bad one.
XmlIndex read_urdf_xml(const std::string& text, const std::string& path);

/// The inertia checks shared with DH specs: symmetric positive semi-definite and the
/// principal moments obeying the triangle inequality (each at most the sum of the other
/// two), to a relative 1e-9 of the trace. Empty when fine, else what is wrong.
std::string inertia_problem(const Mat3& I);

}  // namespace urdf_detail
}  // namespace cdcsynth
