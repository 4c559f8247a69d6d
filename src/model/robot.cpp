#include "cdcsynth/model/robot.hpp"

#include <algorithm>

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
    case ParameterKind::Armature: return "armature";
    case ParameterKind::Viscous: return "viscous";
    case ParameterKind::Coulomb: return "coulomb";
  }
  return "?";
}

std::string UncertainParameter::name() const {
  const bool joint = kind == ParameterKind::Armature || kind == ParameterKind::Viscous ||
                     kind == ParameterKind::Coulomb;
  return (joint ? "joint" : "link") + std::to_string(body + 1) + "." + to_string(kind);
}

std::string UncertainParameter::alias() const {
  return body_name.empty() ? std::string() : body_name + "." + to_string(kind);
}

std::string parameter_order(const UncertaintySet& set) {
  std::string out;
  for (const UncertainParameter& p : set.parameters) {
    out += (out.empty() ? "" : ", ") + p.name();
    if (!p.alias().empty() && p.alias() != p.name()) out += " (" + p.alias() + ")";
  }
  return out.empty() ? "none (the set has no uncertain parameter)" : out;
}

bool RobotDescription::has_drive_train() const {
  for (const Body& b : bodies)
    if (b.armature != 0.0 || b.viscous != 0.0 || b.coulomb != 0.0) return true;
  return false;
}

void merge_rigid(double& mass, Vec3& com, Mat3& inertia, double m, const Vec3& c, const Mat3& I) {
  if (m <= 0.0 && I.isZero(0.0)) return;
  const double mt = mass + m;
  const Vec3 ct = mt > 0.0 ? Vec3((mass * com + m * c) / mt) : com;
  // Inertia about the new centre of mass: shift each part's inertia (parallel axis).
  auto shift = [](double mm, const Vec3& d) {
    return Mat3(mm * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()));
  };
  inertia = inertia + shift(mass, com - ct) + I + shift(m, c - ct);
  com = ct;
  mass = mt;
}

void add_point_mass(Body& b, double mass, const Vec3& p) {
  if (mass <= 0.0) return;
  merge_rigid(b, mass, p, Mat3::Zero());
}

void add_payload(RobotDescription& r, const UncertaintySet& set, double mass) {
  if (mass <= 0.0) return;
  const Transform& t = r.tool;
  const double share = set.payload_max > 0.0 ? mass / set.payload_max : 0.0;
  merge_rigid(r.bodies.back(), mass, t.R * set.payload_com + t.p,
              share * (t.R * set.payload_inertia * t.R.transpose()));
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
      case ParameterKind::Armature: b.armature *= 1.0 + d; break;
      case ParameterKind::Viscous: b.viscous *= 1.0 + d; break;
      case ParameterKind::Coulomb: b.coulomb *= 1.0 + d; break;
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
  add_payload(r, set, point.payload);
  return r;
}

PlantPoint corner(const UncertaintySet& set, const std::string& signs, double payload) {
  PlantPoint p;
  p.payload = payload;
  if (signs.find('=') != std::string::npos) {  // by name: NAME=+,NAME=-
    p.relative.assign(set.size(), 0.0);
    std::vector<bool> given(set.size(), false);
    size_t start = 0;
    while (start <= signs.size()) {
      const size_t end = std::min(signs.find(',', start), signs.size());
      const std::string item = signs.substr(start, end - start);
      const size_t eq = item.find('=');
      const std::string name = item.substr(0, eq), sign = eq == std::string::npos ? "" : item.substr(eq + 1);
      if (eq == std::string::npos || (sign != "+" && sign != "-"))
        throw InputError("corner", "'" + item + "' is not NAME=+ or NAME=-");
      int k = 0;
      while (k < set.size() && set.parameters[k].name() != name && set.parameters[k].alias() != name) ++k;
      if (k == set.size())
        throw InputError("corner", "'" + name + "' is not an uncertain parameter; the set has " + parameter_order(set));
      if (given[k]) throw InputError("corner", "'" + name + "' is given twice");
      given[k] = true;
      p.relative[k] = (sign == "+" ? 1.0 : -1.0) * set.parameters[k].bound;
      start = end + 1;
    }
    return p;
  }
  if (static_cast<int>(signs.size()) != set.size())
    throw InputError("corner", "expected " + std::to_string(set.size()) +
                                   " signs (one + or - per uncertain parameter, in this order: " +
                                   parameter_order(set) + "), got '" + signs +
                                   "'; or name them: NAME=+,NAME=-");
  for (int k = 0; k < set.size(); ++k) {
    if (signs[k] != '+' && signs[k] != '-')
      throw InputError("corner", "character " + std::to_string(k + 1) + " of '" + signs +
                                     "' is not + or -");
    p.relative.push_back((signs[k] == '+' ? 1.0 : -1.0) * set.parameters[k].bound);
  }
  return p;
}

}  // namespace cdcsynth
