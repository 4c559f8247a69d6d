#pragma once
// The robot as the dynamics engine sees it: a serial chain of revolute joints, each body
// frame with its origin on its joint axis and the joint rotating about the body's z axis.
// Spec loading (DH standard, DH modified, URDF) converts to this form once; the engine
// never sees DH parameters. The uncertainty set and the perturbed "true plant" live here
// too, because both are statements about the description's parameters.
#include <Eigen/Core>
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
};

struct RobotDescription {
  std::string name;
  std::vector<Body> bodies;
  Transform tool;                           // last body frame -> tool frame
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);     // m/s^2, gravitational acceleration, base frame
  std::vector<double> torque_limit;         // N m per joint (+inf when not given)
  std::vector<double> q_min, q_max;         // rad per joint (+-inf when not given)
  int dof() const { return static_cast<int>(bodies.size()); }
};

/// One uncertain parameter: the relative error of a body's mass, length or inertia lies in
/// [-bound, +bound]. "Length" scales the body's centre of mass and the translation from
/// its frame to the next joint (or to the tool frame for the last body) together, so a
/// point mass at the link's end moves with it. "Inertia" scales the tensor as given.
enum class ParameterKind { Mass, Length, Inertia };
const char* to_string(ParameterKind kind);

struct UncertainParameter {
  int body = 0;
  ParameterKind kind = ParameterKind::Mass;
  double bound = 0.0;  // relative, e.g. 0.01 for +-1 %
  std::string name() const;  // e.g. "link2.mass"
};

struct UncertaintySet {
  std::vector<UncertainParameter> parameters;  // only parameters that change the dynamics
  double payload_min = 0.0;                    // kg
  double payload_max = 0.0;                    // kg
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

/// "+-+" -> the corner with relative errors (+bound, -bound, +bound). Throws InputError
/// naming the allowed form when the string has the wrong length or other characters.
PlantPoint corner(const UncertaintySet& set, const std::string& signs, double payload);

}  // namespace cdcsynth
