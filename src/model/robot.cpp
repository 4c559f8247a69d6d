#include "cdcsynth/model/robot.hpp"

#include <cmath>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

Transform Transform::rot_x(double a) {
  Transform t;
  const double c = std::cos(a), s = std::sin(a);
  t.R << 1, 0, 0, 0, c, -s, 0, s, c;
  return t;
}

Transform Transform::rot_z(double a) {
  Transform t;
  const double c = std::cos(a), s = std::sin(a);
  t.R << c, -s, 0, s, c, 0, 0, 0, 1;
  return t;
}

Transform Transform::trans(const Vec3& p) {
  Transform t;
  t.p = p;
  return t;
}

Transform Transform::rpy(const Vec3& xyz, const Vec3& rpy) {
  const double cr = std::cos(rpy.x()), sr = std::sin(rpy.x());
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  Mat3 rx, ry, rz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  Transform t;
  t.R = rz * ry * rx;
  t.p = xyz;
  return t;
}

const char* to_string(ParameterKind kind) {
  switch (kind) {
    case ParameterKind::Mass: return "mass";
    case ParameterKind::Length: return "length";
    case ParameterKind::Inertia: return "inertia";
  }
  return "?";
}

std::string UncertainParameter::name() const {
  return "link" + std::to_string(body + 1) + "." + to_string(kind);
}

void add_point_mass(Body& b, double mass, const Vec3& p) {
  if (mass <= 0.0) return;
  const double m0 = b.mass, m = m0 + mass;
  const Vec3 c = (m0 * b.com + mass * p) / m;
  // Inertia about the new centre of mass: shift each part's inertia (parallel axis).
  auto shift = [](double mm, const Vec3& d) {
    return Mat3(mm * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()));
  };
  b.inertia = b.inertia + shift(m0, b.com - c) + shift(mass, p - c);
  b.com = c;
  b.mass = m;
}

RobotDescription perturbed(const RobotDescription& nominal, const UncertaintySet& set,
                           const PlantPoint& point) {
  if (!point.relative.empty() && static_cast<int>(point.relative.size()) != set.size())
    throw InputError("plant", "expected " + std::to_string(set.size()) +
                                  " relative errors (one per uncertain parameter), got " +
                                  std::to_string(point.relative.size()));
  RobotDescription r = nominal;
  const int n = r.dof();
  for (int k = 0; k < static_cast<int>(point.relative.size()); ++k) {
    const UncertainParameter& par = set.parameters[k];
    const double d = point.relative[k];
    if (std::fabs(d) > par.bound + 1e-12)
      throw InputError("plant", par.name() + ": relative error " + std::to_string(d) +
                                    " is outside the uncertainty bound +-" +
                                    std::to_string(par.bound));
    Body& b = r.bodies[par.body];
    switch (par.kind) {
      case ParameterKind::Mass: b.mass *= 1.0 + d; break;
      case ParameterKind::Inertia: b.inertia *= 1.0 + d; break;
      case ParameterKind::Length:
        b.com *= 1.0 + d;
        if (par.body + 1 < n)
          r.bodies[par.body + 1].placement.p *= 1.0 + d;
        else
          r.tool.p *= 1.0 + d;
        break;
    }
  }
  if (point.payload < 0.0)
    throw InputError("payload", "must be >= 0 kg, got " + std::to_string(point.payload));
  add_point_mass(r.bodies.back(), point.payload, r.tool.p);
  return r;
}

PlantPoint corner(const UncertaintySet& set, const std::string& signs, double payload) {
  if (static_cast<int>(signs.size()) != set.size())
    throw InputError("corner", "expected " + std::to_string(set.size()) +
                                   " signs (one + or - per uncertain parameter), got '" + signs +
                                   "'");
  PlantPoint p;
  p.payload = payload;
  for (int k = 0; k < set.size(); ++k) {
    if (signs[k] != '+' && signs[k] != '-')
      throw InputError("corner", "character " + std::to_string(k + 1) + " of '" + signs +
                                     "' is not + or -");
    p.relative.push_back((signs[k] == '+' ? 1.0 : -1.0) * set.parameters[k].bound);
  }
  return p;
}

}  // namespace cdcsynth
