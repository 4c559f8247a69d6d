// The spec's robot sections beyond the links: spec_robot.hpp.
#include "spec_robot.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

namespace cdcsynth::spec_detail {

namespace {
using yaml::Field;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

// robot.tip and robot.locked: which part of a URDF's tree is the arm.
UrdfOptions read_urdf_options(const Field& f) {
  UrdfOptions o;
  o.spec_file = f.file();
  o.tip_line = f["urdf"].line();
  if (f["tip"].defined()) o.tip = f["tip"].text(), o.tip_line = f["tip"].line();
  const Field locked = f["locked"];
  if (locked.defined()) {
    if (!locked.is_map()) locked.fail("expected a map {joint name: value (rad, or m if prismatic)}");
    for (auto it = locked.node().begin(); it != locked.node().end(); ++it) {
      if (!it->first.IsScalar()) locked.fail("every key must be a joint name");
      const std::string name = it->first.as<std::string>();
      const Field v = locked[name];
      o.locked.push_back({name, v.real(), v.line()});
    }
  }
  return o;
}

// robot.drive_train: per-joint armature, viscous and Coulomb friction (a number for every
// joint or a list), replacing what the URDF gives; and v_s of the smoothed Coulomb term.
void read_drive_train(const Field& f, RobotDescription& robot) {
  if (!f.defined()) return;
  f.expect_keys({"armature", "viscous", "coulomb", "coulomb_velocity"});
  const int n = robot.dof();
  auto read = [&](const char* key, double Body::*member, const char* unit) {
    const Field k = f[key];
    if (!k.defined()) return;
    const VecN v = k.vec_n(n);
    for (int i = 0; i < n; ++i) {
      if (!(v[i] >= 0 && std::isfinite(v[i])))
        k.fail(std::string("every value must be a finite number >= 0 ") + unit);
      robot.bodies[i].*member = v[i];
    }
  };
  read("armature", &Body::armature, "kg m^2 (the reflected rotor inertia J_m G^2)");
  read("viscous", &Body::viscous, "N m s/rad");
  read("coulomb", &Body::coulomb, "N m");
  if (f["coulomb_velocity"].defined()) robot.coulomb_velocity = f["coulomb_velocity"].positive();
}

// The payload: [min, max] kg, one number (max), or a body {mass, com, inertia}.
void read_payload(const Field& p, UncertaintySet& set) {
  if (!p.defined()) return;
  if (p.is_map()) {
    p.expect_keys({"mass", "com", "inertia"});
    p["mass"].require();
    read_payload(p["mass"], set);
    if (p["com"].defined()) set.payload_com = p["com"].vec3();
    if (p["inertia"].defined()) {
      set.payload_inertia = p["inertia"].inertia();
      const std::string bad = urdf_detail::inertia_problem(set.payload_inertia);
      if (!bad.empty()) p["inertia"].fail("the payload's inertia " + bad);
      if (!(set.payload_max > 0)) p["inertia"].fail("needs a payload mass range with max > 0 kg");
    }
    return;
  }
  if (p.is_scalar()) {
    set.payload_min = 0.0;
    set.payload_max = p.non_negative();
  } else {
    const std::vector<double> r = p.reals(2);
    if (r[0] < 0 || r[1] < r[0]) p.fail("expected [min, max] in kg with 0 <= min <= max");
    set.payload_min = r[0];
    set.payload_max = r[1];
  }
}

static std::string g6(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// A posture the robot cannot take is an input error, before any analysis. Cycloidal and
// quintic rest-to-rest profiles are monotone in each joint, so their end points bound them;
// a CSV trajectory is checked at every row.
void check_limits_at_input(const Field& root, const Spec& s) {
  const RobotDescription& r = s.robot;
  auto check = [&](const VecN& q, const Field& where, const std::string& when) {
    for (int i = 0; i < s.dof(); ++i) {
      const double lo = i < int(r.q_min.size()) ? r.q_min[i] : -kInf;
      const double hi = i < int(r.q_max.size()) ? r.q_max[i] : kInf;
      if (q[i] >= lo && q[i] <= hi) continue;
      const std::string name = i < int(r.joint_names.size()) ? r.joint_names[i] : "joint" + std::to_string(i + 1);
      where.fail("joint " + std::to_string(i + 1) + " (" + name + ") at " + when + ": q = " +
                 g6(q[i]) + " rad is outside its limits [" + g6(lo) + ", " + g6(hi) +
                 "] rad; the robot cannot take this posture");
    }
  };
  const Field t = root["trajectory"];
  if (s.trajectory.type != "csv") {
    const std::string T = g6(s.trajectory.duration) + " s";
    if (t.defined()) {
      check(s.trajectory.q_init, t["q_init"], "t = 0 s (trajectory start)");
      check(s.trajectory.q_final, t["q_final"], "t = " + T + " (trajectory end)");
    } else {
      check(s.trajectory.q_init, root["robot"],
            "t = 0 s (no trajectory given: the default is to stand still at q = 0; give a "
            "trajectory inside the limits)");
    }
  }
  if (s.trajectory.type == "csv") {
    // Every row t, q_1..q_n (the spline between rows is the trajectory's business, a layer
    // up; rows that do not parse are left to its reader's errors).
    std::ifstream in(s.trajectory.file);
    std::string line;
    while (std::getline(in, line)) {
      for (char& ch : line)
        if (ch == ',') ch = ' ';
      std::istringstream row(line);
      double time = 0;
      VecN q(s.dof());
      if (!(row >> time)) continue;  // a header
      bool ok = true;
      for (int i = 0; i < s.dof() && ok; ++i) ok = static_cast<bool>(row >> q[i]);
      if (ok) check(q, t["file"], "t = " + g6(time) + " s (CSV trajectory row)");
    }
  }
  if (s.initial_q) check(*s.initial_q, root["initial_state"]["q"], "t = 0 s (initial_state)");
}


void warn_payloads_outside_set(const Field& payloads, const Spec& s) {
  const UncertaintySet& u = s.uncertainty;
  for (double m : s.payloads)
    if (m < u.payload_min || m > u.payload_max)
      std::cerr << "cdcsynth: warning: " << payloads.file() << ":" << payloads.line()
                << ": payloads: " << g6(m) << " kg lies outside the uncertainty set's payload range ["
                << g6(u.payload_min) << ", " << g6(u.payload_max)
                << "] kg; its runs test a plant the analysis does not cover\n";
}

}  // namespace cdcsynth::spec_detail
