// The spec's robot sections beyond the links: spec_robot.hpp.
#include "spec_robot.hpp"

#include <cmath>
#include <fstream>
#include <functional>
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

// Every row `t, q_1..q_n` of a CSV trajectory that parses, in file order (the spline between
// rows is the trajectory's business, a layer up; rows that do not parse, a header among
// them, are left to its reader's errors).
static void for_each_csv_row(const std::string& file, int dof, const std::function<void(double, const VecN&)>& fn) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    for (char& ch : line)
      if (ch == ',') ch = ' ';
    std::istringstream row(line);
    double time = 0;
    VecN q(dof);
    if (!(row >> time)) continue;
    bool ok = true;
    for (int i = 0; i < dof && ok; ++i) ok = static_cast<bool>(row >> q[i]);
    if (ok) fn(time, q);
  }
}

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
    for_each_csv_row(s.trajectory.file, s.dof(), [&](double time, const VecN& q) {
      check(q, t["file"], "t = " + g6(time) + " s (CSV trajectory row)");
    });
  }
  if (s.initial_q) check(*s.initial_q, root["initial_state"]["q"], "t = 0 s (initial_state)");
  check_velocity_limits_at_input(root, s);
}

// A desired velocity above a joint's velocity limit is an input error too. The cycloidal
// profile q_init + dq (u - sin(2 pi u)/(2 pi)), u = t/T, has q'_d = dq (1 - cos(2 pi u))/T,
// largest at t = T/2: 2|dq|/T; the quintic dq u^3 (10 - 15u + 6u^2) has q'_d = 30 dq u^2 (1-u)^2 / T,
// largest at t = T/2: 15|dq|/(8T). A CSV trajectory is checked between consecutive rows: by
// the mean value theorem any curve through two rows reaches their difference quotient
// somewhere between them, so a quotient above the limit proves the trajectory exceeds it.
void check_velocity_limits_at_input(const Field& root, const Spec& s) {
  const RobotDescription& r = s.robot;
  auto limit = [&](int i) { return i < int(r.qd_limit.size()) ? r.qd_limit[i] : kInf; };
  auto name = [&](int i) {
    return "joint " + std::to_string(i + 1) + " (" +
           (i < int(r.joint_names.size()) ? r.joint_names[i] : "joint" + std::to_string(i + 1)) + ")";
  };
  const Field t = root["trajectory"];
  if (s.trajectory.type == "cycloidal" || s.trajectory.type == "quintic") {
    const double T = s.trajectory.duration;
    const double factor = s.trajectory.type == "cycloidal" ? 2.0 : 15.0 / 8.0;
    for (int i = 0; i < s.dof(); ++i) {
      const double peak = factor * std::fabs(s.trajectory.q_final[i] - s.trajectory.q_init[i]) / T;
      if (peak <= limit(i)) continue;
      (t["duration"].defined() ? t["duration"] : t).fail(
          name(i) + " at t = " + g6(T / 2) + " s: the " + s.trajectory.type + " profile's q'_d = " + g6(peak) +
          " rad/s exceeds its velocity limit " + g6(limit(i)) + " rad/s; a duration of at least " +
          g6(T * peak / limit(i)) + " s keeps it within");
    }
  }
  if (s.trajectory.type == "csv") {
    bool have = false;
    double t0 = 0;
    VecN q0(s.dof());
    for_each_csv_row(s.trajectory.file, s.dof(), [&](double time, const VecN& q) {
      if (have && time > t0)
        for (int i = 0; i < s.dof(); ++i) {
          const double quotient = std::fabs(q[i] - q0[i]) / (time - t0);
          if (quotient <= limit(i)) continue;
          t["file"].fail(name(i) + " between t = " + g6(t0) + " s and t = " + g6(time) +
                         " s (CSV trajectory rows): q'_d reaches " + g6(quotient) +
                         " rad/s (the rows' difference quotient) and exceeds its velocity limit " + g6(limit(i)) +
                         " rad/s");
        }
      have = true, t0 = time, q0 = q;
    });
  }
  if (s.initial_qd)
    for (int i = 0; i < s.dof(); ++i)
      if (std::fabs((*s.initial_qd)[i]) > limit(i))
        root["initial_state"]["qd"].fail(name(i) + " at t = 0 s (initial_state): q' = " + g6((*s.initial_qd)[i]) +
                                         " rad/s exceeds its velocity limit " + g6(limit(i)) + " rad/s");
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
