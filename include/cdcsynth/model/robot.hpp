#pragma once
// The robot as the dynamics engine sees it: a serial chain of revolute joints, each body
// frame with its origin on its joint axis and the joint rotating about the body's z axis.
// Spec loading (DH standard, DH modified, URDF) converts to this form once; the engine
// never sees DH parameters. The uncertainty set and the perturbed "true plant" live here
// too, because both are statements about the description's parameters.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace cdcsynth {

constexpr int kMaxDof = 8;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
/// Joint-space vector and matrix: dynamic size up to kMaxDof, stored inline (never on the heap).
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;

/// A rigid transform: x_parent = R x_child + p.
struct Transform {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  Transform operator*(const Transform& o) const { return {R * o.R, R * o.p + p}; }
  static Transform rot_x(double a);
  static Transform rot_z(double a);
  static Transform trans(const Vec3& p);
  static Transform rpy(const Vec3& xyz, const Vec3& rpy);  // URDF convention: R = Rz(y) Ry(p) Rx(r)
};

/// One body of the chain, in the engine's convention.
struct Body {
  std::string name;
  /// Frame of the previous body (the base for body 0) -> this body's frame at q = 0.
  /// The joint offset is folded in: the body frame at angle q is placement * Rz(q).
  Transform placement;
  double mass = 0.0;         // kg
  Vec3 com = Vec3::Zero();   // m, in the body frame, from the joint-axis origin
  Mat3 inertia = Mat3::Zero();  // kg m^2, about the centre of mass, body-frame axes
  // Drive train of the joint that turns this body (docs/spec.md, "Drive train"):
  double armature = 0.0;  // kg m^2, reflected rotor inertia J_m G^2, added to D's diagonal
  double viscous = 0.0;   // N m s/rad, friction torque viscous * q'
  double coulomb = 0.0;   // N m, friction torque coulomb * q' / sqrt(q'^2 + v_s^2)
};

/// One body of a URDF robot as the file writes it (the report's robot table shows these, not
/// the engine's rotated body frames): the joint that turns it and its link, before and after
/// merging what is rigidly attached (fixed or locked joints, links off the chain).
struct UrdfBodySource {
  std::string joint, link;
  Vec3 origin_xyz = Vec3::Zero(), origin_rpy = Vec3::Zero();  // m, rad: the joint's <origin>, parent link frame
  Vec3 axis = Vec3::UnitZ();                                   // the joint's <axis>, as written
  bool has_inertial = false;
  double mass = 0.0;                                           // kg, the link's own <inertial>
  Vec3 com_xyz = Vec3::Zero(), com_rpy = Vec3::Zero();         // m, rad: its <origin>
  std::array<double, 6> inertia{};  // kg m^2: ixx, ixy, ixz, iyy, iyz, izz, in the <inertial> origin's axes
  std::vector<std::string> merged;  // links merged into this body ("tool0 by fixed joint 'wrist_3_link-tool0_fixed_joint'")
  // After merging, in the link's own frame (axes of the URDF link, not of the <inertial>):
  double merged_mass = 0.0;                                    // kg
  Vec3 merged_com = Vec3::Zero();                              // m
  Mat3 merged_inertia = Mat3::Zero();                          // kg m^2, about merged_com
};

struct RobotDescription {
  std::string name;
  std::vector<Body> bodies;
  Transform tool;                           // last body frame -> tool frame
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);     // m/s^2, gravitational acceleration, base frame
  std::vector<double> torque_limit;         // N m per joint (+inf when not given)
  std::vector<double> q_min, q_max;         // rad per joint (+-inf when not given)
  std::vector<double> qd_limit;             // rad/s per joint (+inf when not given)
  double coulomb_velocity = 0.01;           // rad/s, v_s of the smoothed Coulomb friction
  /// Joint names (the URDF's; "joint1".. for DH), one per body.
  std::vector<std::string> joint_names;
  /// What the loader did to the file's tree (fixed joints merged, locked joints, links off
  /// the chain merged where they attach), one line each, for `analyze` and the report.
  std::vector<std::string> load_notes;
  /// Warnings about implausible but accepted values (printed by the command line).
  std::vector<std::string> warnings;
  /// A URDF robot: one per body, the file's own numbers (empty for DH).
  std::vector<UrdfBodySource> urdf_source;
  bool has_drive_train() const;
  int dof() const { return static_cast<int>(bodies.size()); }
};

/// One uncertain parameter: the relative error of a body's mass, length or inertia lies in
/// [-bound, +bound]. "Length" scales the body's centre of mass and the translation from
/// its frame to the next joint (or to the tool frame for the last body) together, so a
/// point mass at the link's end moves with it. "Inertia" scales the tensor as given.
/// "Armature", "Viscous", "Coulomb" scale the joint's drive-train coefficients.
enum class ParameterKind { Mass, Length, Inertia, Armature, Viscous, Coulomb };
const char* to_string(ParameterKind kind);

struct UncertainParameter {
  int body = 0;
  ParameterKind kind = ParameterKind::Mass;
  double bound = 0.0;  // relative, e.g. 0.01 for +-1 %
  std::string body_name;  // the body's own name (a URDF's link name, a DH link's name)
  std::string name() const;   // e.g. "link2.mass": by position, the same for every robot
  std::string alias() const;  // e.g. "iiwa_link_3.mass" (body_name.kind); "" when no body_name
};

struct UncertaintySet {
  std::vector<UncertainParameter> parameters;  // only parameters that change the dynamics
  double payload_min = 0.0;                    // kg
  double payload_max = 0.0;                    // kg
  /// The payload as a body: its centre of mass in the tool frame (m) and its inertia
  /// about that centre in tool-frame axes (kg m^2) at payload_max; a payload of m kg has
  /// m / payload_max of it (the same shape). Zero: a point mass at the tool origin.
  Vec3 payload_com = Vec3::Zero();
  Mat3 payload_inertia = Mat3::Zero();
  int size() const { return static_cast<int>(parameters.size()); }
};

/// A point of the uncertainty set: relative errors (one per parameter) and a payload.
struct PlantPoint {
  std::vector<double> relative;
  double payload = 0.0;  // kg, a point mass at the tool frame added to the last body
};

/// The perturbed description: masses times (1 + dm), lengths times (1 + dl), inertias
/// times (1 + dI), then the payload added to the last body. `point.relative` may be empty
/// (no parameter error). Throws InputError when a relative error is outside its bound by
/// more than 1e-12 or the vector has the wrong length.
RobotDescription perturbed(const RobotDescription& nominal, const UncertaintySet& set,
                           const PlantPoint& point);

/// Adds a point mass at position `p` (last-body frame) to body `b`, keeping its inertia
/// about the new centre of mass consistent (parallel-axis theorem).
void add_point_mass(Body& b, double mass, const Vec3& p);

/// Adds a payload of `mass` kg, shaped as the set says, to the last body of `r`.
void add_payload(RobotDescription& r, const UncertaintySet& set, double mass);

/// Merges a rigid body (mass m, centre c, inertia I about c; c and I in the frame of
/// (mass, com, inertia)) into (mass, com, inertia): the total mass, the combined centre
/// and the inertia about it by the parallel-axis theorem. The one function every merge
/// (fixed joints, links off the chain, payload) goes through.
void merge_rigid(double& mass, Vec3& com, Mat3& inertia, double m, const Vec3& c, const Mat3& I);
inline void merge_rigid(Body& b, double m, const Vec3& c, const Mat3& I) {
  merge_rigid(b.mass, b.com, b.inertia, m, c, I);
}

/// "+-+" -> the corner with relative errors (+bound, -bound, +bound). Throws InputError
/// naming the allowed form when the string has the wrong length or other characters.
/// A corner of the set: `signs` is one + or - per parameter in the set's order, or a
/// comma-separated list of NAME=+ / NAME=- by name() or alias() (e.g.
/// "iiwa_link_3.mass=+,joint2.armature=-"); parameters not named stay nominal (0). Throws
/// InputError naming the order (every name) when the signs do not fit.
PlantPoint corner(const UncertaintySet& set, const std::string& signs, double payload);
/// "link1.mass (waist.mass), link1.length (waist.length), ...": the set's order, for messages.
std::string parameter_order(const UncertaintySet& set);

}  // namespace cdcsynth
