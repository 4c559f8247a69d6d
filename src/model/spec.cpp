// Spec loading: YAML -> Spec. Every field, its unit and default: docs/spec.md.
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/model/units.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <limits>

#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "spec_robot.hpp"
#include "yaml_reader.hpp"

namespace cdcsynth {

namespace {

using yaml::Field;
constexpr double kInf = std::numeric_limits<double>::infinity();

// checked_count() with the spec's file and line in the message.
long count_at(const Field& f, double value, long max, const std::string& what, char rounding = 'f') {
  try {
    return checked_count(value, max, f.path(), what, rounding);
  } catch (const InputError& e) {
    f.fail(e.message());
  }
}

Transform read_transform(const Field& f) {
  if (!f.defined()) return Transform{};
  f.expect_keys({"xyz", "rpy"});
  const Vec3 xyz = f["xyz"].defined() ? f["xyz"].vec3() : Vec3::Zero();
  const Vec3 rpy = f["rpy"].defined() ? f["rpy"].vec3() : Vec3::Zero();
  return Transform::rpy(xyz, rpy);
}

struct LinkLimits {
  double torque = kInf, q_min = -kInf, q_max = kInf, qd = kInf;
};

LinkLimits read_limits(const Field& link) {
  LinkLimits l;
  if (link["torque_limit"].defined()) l.torque = link["torque_limit"].positive();
  if (link["qd_limit"].defined()) l.qd = link["qd_limit"].positive();
  if (link["q_limits"].defined()) {
    const std::vector<double> r = link["q_limits"].reals(2);
    if (!(r[0] < r[1])) link["q_limits"].fail("expected [lower, upper] with lower < upper (rad)");
    l.q_min = r[0];
    l.q_max = r[1];
  }
  return l;
}

// Standard DH (Craig's "distal" frames, as the Robotics Toolbox's Link('standard')):
// frame_i = frame_{i-1} Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i), inertials in frame_i.
// Modified DH (Link('modified')): frame_i = frame_{i-1} Tx(a_{i-1}) Rx(alpha_{i-1})
// Rz(theta_i + offset_i) Tz(d_i), the row's a, alpha being a_{i-1}, alpha_{i-1}.
void read_dh_links(const Field& links, bool modified, const Transform& base,
                   const Transform& tool, RobotDescription& robot) {
  links.require();
  if (!links.is_sequence() || links.size() == 0) links.fail("expected a list of links");
  if (links.size() > static_cast<size_t>(kMaxDof))
    links.fail("at most " + std::to_string(kMaxDof) + " links are supported");
  Transform post = base;  // last body frame -> frame where the next joint's DH row starts
  for (size_t i = 0; i < links.size(); ++i) {
    const Field link = links.at(i);
    link.expect_keys({"name", "a", "alpha", "d", "offset", "mass", "com", "inertia",
                      "torque_limit", "q_limits", "qd_limit"});
    const double a = link["a"].real_or(0.0), alpha = link["alpha"].real_or(0.0);
    const double d = link["d"].real_or(0.0), offset = link["offset"].real_or(0.0);
    // A negative a is legal in DH (standard and modified): nothing to check.
    link["mass"].require();
    Body b;
    b.name = link["name"].text_or("link" + std::to_string(i + 1));
    b.mass = link["mass"].non_negative();
    const Vec3 com = link["com"].defined() ? link["com"].vec3() : Vec3::Zero();
    const Mat3 inertia = link["inertia"].defined() ? link["inertia"].inertia() : Mat3::Zero();
    Transform inertial_frame;  // body frame -> frame in which com and inertia are given
    if (!modified) {
      b.placement = post * Transform::rot_z(offset);
      post = Transform::trans(Vec3(0, 0, d)) * Transform::trans(Vec3(a, 0, 0)) *
             Transform::rot_x(alpha);
      inertial_frame = post;
    } else {
      b.placement = post * Transform::trans(Vec3(a, 0, 0)) * Transform::rot_x(alpha) *
                    Transform::trans(Vec3(0, 0, d)) * Transform::rot_z(offset);
      post = Transform{};
      inertial_frame = Transform{};
    }
    b.com = inertial_frame.R * com + inertial_frame.p;
    b.inertia = inertial_frame.R * inertia * inertial_frame.R.transpose();
    const LinkLimits lim = read_limits(link);
    robot.torque_limit.push_back(lim.torque);
    robot.q_min.push_back(lim.q_min);
    robot.q_max.push_back(lim.q_max);
    robot.qd_limit.push_back(lim.qd);
    robot.bodies.push_back(b);
  }
  robot.tool = post * tool;
}

void read_robot(const Field& f, const std::string& spec_dir, RobotDescription& robot) {
  f.require();
  f.expect_keys({"kinematics", "urdf", "tip", "locked", "gravity", "base", "tool", "links",
                 "torque_limits", "velocity_limits", "drive_train"});
  const std::string kin = f["kinematics"].defined()
                              ? f["kinematics"].choice({"dh_standard", "dh_modified", "urdf"})
                              : (f["urdf"].defined() ? "urdf" : "dh_standard");
  const Transform base = read_transform(f["base"]);
  const Transform tool = read_transform(f["tool"]);
  using namespace spec_detail;
  if (kin == "urdf") {
    const Field u = f["urdf"];
    u.require();
    if (f["links"].defined()) f["links"].fail("not allowed with kinematics: urdf (the URDF gives the links)");
    std::filesystem::path p(u.text());
    if (p.is_relative()) p = std::filesystem::path(spec_dir) / p;
    const RobotDescription fromfile = load_urdf(p.string(), u.file(), u.line(), read_urdf_options(f));
    const std::string name = robot.name;
    robot = fromfile;
    robot.name = name;
    robot.bodies[0].placement = base * robot.bodies[0].placement;
    robot.tool = robot.tool * tool;
  } else {
    if (f["urdf"].defined()) f["urdf"].fail("only allowed with kinematics: urdf");
    for (const char* k : {"tip", "locked"})
      if (f[k].defined()) f[k].fail("only allowed with kinematics: urdf");
    read_dh_links(f["links"], kin == "dh_modified", base, tool, robot);
    for (int i = 0; i < robot.dof(); ++i) robot.joint_names.push_back("joint" + std::to_string(i + 1));
  }
  read_drive_train(f["drive_train"], robot);
  robot.gravity = f["gravity"].defined() ? f["gravity"].vec3() : Vec3(0, 0, -9.81);
  // 100 g: beyond that no manipulator model here is meaningful, and 1e300 overflows D, h.
  if (!(robot.gravity.norm() <= 1000.0))
    f["gravity"].fail("|gravity| must be at most 1000 m/s^2 (about 100 g)");
  if (f["torque_limits"].defined()) {
    const std::vector<double> t = f["torque_limits"].reals(robot.bodies.size());
    for (size_t i = 0; i < t.size(); ++i) {
      if (!(t[i] > 0)) f["torque_limits"].fail("every torque limit must be > 0 N m");
      robot.torque_limit[i] = t[i];
    }
  }
  if (f["velocity_limits"].defined()) {
    const std::vector<double> v = f["velocity_limits"].reals(robot.bodies.size());
    for (size_t i = 0; i < v.size(); ++i) {
      if (!(v[i] > 0)) f["velocity_limits"].fail("every velocity limit must be > 0 rad/s");
      robot.qd_limit[i] = v[i];
    }
  }
}

void read_uncertainty(const Field& f, const RobotDescription& robot, UncertaintySet& set) {
  const int n = robot.dof();
  static const char* const kKeys[6] = {"mass", "length", "inertia", "armature", "viscous", "coulomb"};
  std::vector<std::array<double, 6>> bounds(n, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  if (f.defined()) {
    f.expect_keys({"mass", "length", "inertia", "armature", "viscous", "coulomb", "payload", "links"});
    for (int k = 0; k < 6; ++k) {
      const double v = f[kKeys[k]].defined() ? f[kKeys[k]].non_negative() : 0.0;
      for (auto& b : bounds) b[k] = v;
    }
    if (f["links"].defined()) {
      const Field links = f["links"];
      if (!links.is_sequence() || links.size() != static_cast<size_t>(n))
        links.fail("expected a list of " + std::to_string(n) + " maps (one per link)");
      for (int i = 0; i < n; ++i) {
        const Field li = links.at(i);
        if (!li.defined()) continue;
        li.expect_keys({"mass", "length", "inertia", "armature", "viscous", "coulomb"});
        for (int k = 0; k < 6; ++k)
          if (li[kKeys[k]].defined()) bounds[i][k] = li[kKeys[k]].non_negative();
      }
    }
    for (auto& b : bounds)
      for (double v : b)
        if (v >= 1.0) f.fail("relative bounds must be below 1 (100 %)");
    spec_detail::read_payload(f["payload"], set);
  }
  set.parameters = active_parameters(robot, bounds);
}

void read_true_plant(const Field& f, const UncertaintySet& set, PlantPoint& p) {
  p.relative.assign(set.size(), 0.0);
  if (!f.defined()) return;
  f.expect_keys({"factor", "relative"});
  if (f["factor"].defined() && f["relative"].defined())
    f.fail("give either factor or relative, not both");
  const bool factor = f["factor"].defined();
  const Field v = factor ? f["factor"] : f["relative"];
  if (!v.defined()) return;
  std::vector<double> values;
  if (v.is_scalar())
    values.assign(set.size(), v.real());
  else
    values = v.reals(set.size());
  for (int k = 0; k < set.size(); ++k) {
    const double rel = factor ? values[k] - 1.0 : values[k];
    if (std::fabs(rel) > set.parameters[k].bound + 1e-12)
      v.fail(set.parameters[k].name() + ": relative error " + std::to_string(rel) +
             " lies outside the uncertainty set (+-" + std::to_string(set.parameters[k].bound) + ")");
    p.relative[k] = rel;
  }
}

void read_trajectory(const Field& f, const std::string& spec_dir, int n, TrajectorySpec& t) {
  f.require();
  f.expect_keys({"type", "q_init", "q_final", "duration", "file"});
  t.type = f["type"].defined() ? f["type"].choice({"cycloidal", "quintic", "csv"}) : "cycloidal";
  if (t.type == "csv") {
    f["file"].require();
    std::filesystem::path p(f["file"].text());
    if (p.is_relative()) p = std::filesystem::path(spec_dir) / p;
    std::error_code ec;  // a name too long or otherwise unusable is "does not exist" too, not an exception
    if (!std::filesystem::is_regular_file(p, ec)) f["file"].fail("file " + p.string() + " does not exist (or is no file)");
    t.file = p.string();
  } else {
    f["q_init"].require();
    f["q_final"].require();
    t.q_init = f["q_init"].vec_n(n);
    t.q_final = f["q_final"].vec_n(n);
  }
  if (f["duration"].defined()) t.duration = f["duration"].duration();
}

}  // namespace

std::vector<UncertainParameter> active_parameters(
    const RobotDescription& robot, const std::vector<std::array<double, 6>>& bounds) {
  std::vector<UncertainParameter> out;
  const int n = robot.dof();
  for (int i = 0; i < n; ++i) {
    const Body& b = robot.bodies[i];
    const Vec3 next = i + 1 < n ? robot.bodies[i + 1].placement.p : robot.tool.p;
    const bool has[6] = {b.mass > 0.0, next.norm() > 0.0 || b.com.norm() > 0.0,
                         b.inertia.norm() > 0.0, b.armature > 0.0, b.viscous > 0.0,
                         b.coulomb > 0.0};
    const ParameterKind kinds[6] = {ParameterKind::Mass, ParameterKind::Length,
                                    ParameterKind::Inertia, ParameterKind::Armature,
                                    ParameterKind::Viscous, ParameterKind::Coulomb};
    for (int k = 0; k < 6; ++k)
      if (bounds[i][k] > 0.0 && has[k]) out.push_back({i, kinds[k], bounds[i][k], b.name});
  }
  return out;
}

Spec load_spec(const std::string& path) {
  const Field root = yaml::load_file(path);
  root.expect_keys({"name", "description", "robot", "uncertainty", "true_plant", "payloads",
                    "trajectory", "controllers", "ctm", "gains", "sampling", "analysis",
                    "initial_state"});
  Spec s;
  s.path = path;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  s.name = root["name"].text_or(std::filesystem::path(path).stem().string());
  // The name becomes a default folder (report-NAME, sweep-NAME): it must stay one name.
  for (const char c : s.name)
    if (c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      root["name"].fail("must not contain '/', '\\' or control characters (it names the report-NAME folder)");
  if (s.name.empty() || s.name.find("..") != std::string::npos || s.name.front() == '.' || s.name.size() > 200)
    root["name"].fail("must be 1..200 characters, not start with '.' nor contain '..' (it names the report-NAME folder)");
  s.robot.name = s.name;
  read_robot(root["robot"], dir, s.robot);
  for (const std::string& w : s.robot.warnings) std::cerr << "cdcsynth: warning: " << w << "\n";
  const int n = s.dof();
  read_uncertainty(root["uncertainty"], s.robot, s.uncertainty);
  read_true_plant(root["true_plant"], s.uncertainty, s.true_plant);

  if (root["payloads"].defined()) {
    const Field p = root["payloads"];
    s.payloads = p.is_scalar() ? std::vector<double>{p.non_negative()} : p.reals();
    if (s.payloads.empty()) p.fail("expected at least one payload in kg, e.g. [0, 0.5]");
    for (double m : s.payloads)
      if (m < 0) p.fail("payloads must be >= 0 kg");
    spec_detail::warn_payloads_outside_set(p, s);
  }
  if (root["trajectory"].defined()) {
    read_trajectory(root["trajectory"], dir, n, s.trajectory);
  } else {
    s.trajectory.q_init = VecN::Zero(n);
    s.trajectory.q_final = VecN::Zero(n);
  }

  if (root["controllers"].defined()) {
    const Field c = root["controllers"];
    if (!c.is_sequence() || c.size() == 0)
      c.fail("expected a non-empty list, e.g. [ctm, theorem1, theorem2]");
    for (size_t i = 0; i < c.size(); ++i)
      s.controllers.push_back(c.at(i).choice(controller_names()));
  }

  s.ctm.kp = VecN::Constant(n, 100.0);
  s.ctm.kv = VecN::Constant(n, 100.0);
  if (root["ctm"].defined()) {
    const Field c = root["ctm"];
    c.expect_keys({"kp", "kv", "tgamma", "timing"});
    if (c["kp"].defined()) s.ctm.kp = c["kp"].vec_n(n);
    if (c["kv"].defined()) s.ctm.kv = c["kv"].vec_n(n);
    if (c["tgamma"].defined()) s.ctm.tgamma = c["tgamma"].duration();
    if (c["timing"].defined()) s.ctm.timing = c["timing"].choice({"paper", "delay"});
  }

  s.gains.kv = VecN::Constant(n, 20.0);
  s.gains.kp = VecN::Constant(n, 100.0);
  if (root["gains"].defined()) {
    const Field g = root["gains"];
    g.expect_keys({"kv", "kp", "ks", "ko", "gamma", "delta"});
    if (g["kv"].defined()) s.gains.kv = g["kv"].vec_n(n);
    if (g["kp"].defined()) s.gains.kp = g["kp"].vec_n(n);
    if (g["ks"].defined()) s.gains.ks = g["ks"].positive();
    if (g["ko"].defined()) s.gains.ko = g["ko"].non_negative();
    if (g["gamma"].defined()) s.gains.gamma = g["gamma"].positive();
    if (g["delta"].defined()) s.gains.delta = g["delta"].non_negative();
    for (int i = 0; i < n; ++i)
      if (!(s.gains.kv[i] > 0 && s.gains.kp[i] > 0))
        g.fail("kv and kp must be > 0 (otherwise A of (7) is not Hurwitz)");
  }

  if (root["sampling"].defined()) {
    const Field sm = root["sampling"];
    sm.expect_keys({"talpha", "tbeta", "substeps"});
    if (sm["talpha"].defined()) s.sampling.talpha = sm["talpha"].duration();
    if (sm["tbeta"].defined()) s.sampling.tbeta = sm["tbeta"].durations();
    if (sm["substeps"].defined()) {
      const long k = sm["substeps"].integer();
      if (k < 1 || k > limits::kMaxSubsteps)
        sm["substeps"].fail("must be an integer in 1.." + std::to_string(limits::kMaxSubsteps));
      s.sampling.substeps = static_cast<int>(k);
    }
    for (double tb : s.sampling.tbeta) {
      const std::string problem = tick_period_problem(tb, s.sampling.talpha);
      if (!problem.empty()) sm["tbeta"].fail(problem);
    }
  }

  if (root["analysis"].defined()) {
    const Field a = root["analysis"];
    a.expect_keys({"seed", "budget", "kappa", "rho"});
    if (a["seed"].defined()) {
      const long seed = a["seed"].integer();
      if (seed < 0 || seed > 4294967295L) a["seed"].fail("must be an integer in 0..4294967295");
      s.analysis.seed = static_cast<unsigned>(seed);
    }
    if (a["budget"].defined()) {
      s.analysis.budget = a["budget"].integer();
      if (s.analysis.budget < 100 || s.analysis.budget > limits::kMaxBudget)
        a["budget"].fail("must be an integer in 100.." + std::to_string(limits::kMaxBudget) + " evaluations");
    }
    if (a["kappa"].defined() && a["kappa"].text() != "auto") s.analysis.kappa = a["kappa"].positive();
    if (a["rho"].defined()) s.analysis.rho = a["rho"].non_negative();
  }

  // Counts (docs/robustness.md). A csv trajectory's own span is checked where the file
  // is used (tick_period, make_disturbance_problem); its `duration` key here all the same.
  {
    const Field where = root["trajectory"]["duration"].defined() ? root["trajectory"]["duration"]
                        : root["sampling"]["talpha"].defined()   ? root["sampling"]["talpha"]
                                                                 : root["trajectory"];
    const std::string T = format_duration(s.trajectory.duration);
    count_at(where, s.trajectory.duration / s.sampling.talpha, limits::kMaxTicks,
             "the number of simulation ticks (trajectory.duration / sampling.talpha = " + T + " / " +
                 format_duration(s.sampling.talpha) + ")", 'r');
    for (double tb : s.sampling.tbeta)
      count_at(where, s.trajectory.duration / tb + 1, limits::kMaxFeedforwardSamples,
               "the number of held feedforward samples (trajectory.duration / sampling.tbeta + 1 = " + T + " / " +
                   format_duration(tb) + " + 1)");
  }
  count_at(root["ctm"]["tgamma"].defined() ? root["ctm"]["tgamma"] : root["ctm"], s.ctm.tgamma / s.sampling.talpha,
           limits::kMaxTicks, "T_gamma / T_alpha", 'r');

  if (root["initial_state"].defined()) {
    const Field is = root["initial_state"];
    is.expect_keys({"q", "qd"});
    if (is["q"].defined()) s.initial_q = is["q"].vec_n(n);
    if (is["qd"].defined()) s.initial_qd = is["qd"].vec_n(n);
  }
  spec_detail::check_limits_at_input(root, s);
  return s;
}

}  // namespace cdcsynth

namespace cdcsynth {

RunInputs run_inputs(const Spec& spec) {
  RunInputs r;
  r.spec_path = spec.path;
  r.name = spec.name;
  r.robot = &spec.robot;
  r.uncertainty = &spec.uncertainty;
  r.true_plant = spec.true_plant;
  r.payloads = spec.payloads;
  r.controllers = spec.controllers;
  r.trajectory = spec.trajectory;
  r.ctm = spec.ctm;
  r.gains = spec.gains;
  r.sampling = spec.sampling;
  r.analysis = spec.analysis;
  r.initial_q = spec.initial_q;
  r.initial_qd = spec.initial_qd;
  return r;
}

RobotDescription plant_description(const Spec& spec, const std::string& which, double payload) {
  PlantPoint p;
  if (which == "nominal") {
    p.payload = payload;
  } else if (which == "true") {
    p = spec.true_plant;
    p.payload = payload;
  } else if (which.rfind("corner:", 0) == 0) {
    p = corner(spec.uncertainty, which.substr(7), payload);
  } else {
    throw InputError("--plant", "'" + which + "' is not a plant; use nominal, true or corner:" +
                                    std::string(spec.uncertainty.size(), '+') + " (one sign per "
                                    "uncertain parameter, in this order: " + parameter_order(spec.uncertainty) +
                                    ") or corner:NAME=+,NAME=-");
  }
  return perturbed(spec.robot, spec.uncertainty, p);
}

}  // namespace cdcsynth
