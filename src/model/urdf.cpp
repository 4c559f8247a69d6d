// URDF -> RobotDescription via urdfdom (tree, poses, limits) and urdf_xml.cpp (lines,
// validation, Drake's actuator data). The chain is the path from the root link to the
// tip; revolute and continuous joints on it become bodies. Everything else that is rigidly
// attached - links behind fixed or locked joints, on the path or off it - is merged into
// the body it hangs from (merge_rigid), and each merge is noted in load_notes.
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/urdf.hpp"

namespace cdcsynth {

namespace {

using urdf::Joint;
constexpr double kInf = std::numeric_limits<double>::infinity();

Transform to_transform(const urdf::Pose& pose) {
  Transform t;
  t.p = Vec3(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  t.R = q.normalized().toRotationMatrix();
  return t;
}

std::string g(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

/// Collects urdfdom's console messages instead of letting them reach the terminal, so a
/// refused file gives one clean error (its first message) and an accepted one none.
class Capture : public console_bridge::OutputHandler {
 public:
  Capture() { console_bridge::useOutputHandler(this); }
  ~Capture() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

bool movable_type(int type) {
  return type == Joint::REVOLUTE || type == Joint::CONTINUOUS || type == Joint::PRISMATIC;
}

class Loader {
 public:
  Loader(const std::string& path, const urdf::ModelInterface& model,
         const urdf_detail::XmlIndex& xml, const UrdfOptions& opt)
      : path_(path), model_(model), xml_(xml), opt_(opt) {}

  RobotDescription run() {
    read_locks();
    for (const auto& [name, j] : model_.joints_) {
      const urdf_detail::XmlJoint* xj = xml_.joint(name);
      if (j->mimic && !locks_.count(name))
        throw InputError(path_, xj ? xj->mimic_line : 0, "joint '" + name + "' mimic",
                         "a mimic joint (coupled to '" + j->mimic->joint_name +
                             "') is not modelled; lock it in the spec (robot.locked: {" + name +
                             ": value})");
      if (!movable_type(j->type) && j->type != Joint::FIXED && !locks_.count(name))
        throw InputError(path_, xj ? xj->line : 0, "joint '" + name + "'",
                         "floating and planar joints are not supported; only revolute, "
                         "continuous, prismatic (locked) and fixed");
    }
    const std::vector<urdf::LinkConstSharedPtr> path = chain();
    walk(path);
    return std::move(r_);
  }

 private:
  [[noreturn]] void fail_spec(int line, const std::string& field, const std::string& msg) const {
    throw InputError(opt_.spec_file, line, field, msg);
  }
  int joint_line(const std::string& name) const {
    const urdf_detail::XmlJoint* j = xml_.joint(name);
    return j ? j->line : 0;
  }
  bool effective_movable(const Joint& j) const {
    return movable_type(j.type) && !locks_.count(j.name);
  }

  void read_locks() {
    for (const UrdfOptions::Lock& l : opt_.locked) {
      auto it = model_.joints_.find(l.joint);
      if (it == model_.joints_.end() || !movable_type(it->second->type)) {
        std::string names;
        for (const auto& [n, j] : model_.joints_)
          if (movable_type(j->type)) names += (names.empty() ? "" : ", ") + n;
        fail_spec(l.line, "robot.locked." + l.joint,
                  it == model_.joints_.end()
                      ? "the URDF has no joint of that name; its movable joints: " + names
                      : "is not a movable joint; movable joints: " + names);
      }
      const Joint& j = *it->second;
      if (j.type != Joint::CONTINUOUS && j.limits &&
          (l.value < j.limits->lower || l.value > j.limits->upper))
        fail_spec(l.line, "robot.locked." + l.joint,
                  g(l.value) + " lies outside the joint's limits [" + g(j.limits->lower) + ", " +
                      g(j.limits->upper) + "]");
      locks_[l.joint] = l.value;
    }
  }

  /// Root -> tip, links in order.
  std::vector<urdf::LinkConstSharedPtr> chain() const {
    urdf::LinkConstSharedPtr tip;
    if (!opt_.tip.empty()) {
      tip = model_.getLink(opt_.tip);
      if (!tip) fail_spec(opt_.tip_line, "robot.tip", "the URDF has no link '" + opt_.tip +
                                                          "'; candidates: " + candidate_tips());
    } else {
      // The deepest movable joint; every other movable joint must lie on its path.
      std::vector<urdf::LinkConstSharedPtr> path;
      size_t movable = 0;
      for (const auto& [n, j] : model_.joints_)
        if (effective_movable(*j)) ++movable;
      if (movable == 0)
        throw InputError(path_, 0, "robot", "has no movable (unlocked) joint");
      for (const auto& [n, j] : model_.joints_) {
        if (!effective_movable(*j)) continue;
        const auto p = path_to(model_.getLink(j->child_link_name));
        size_t on = 0;
        for (const auto& l : p)
          if (l->parent_joint && effective_movable(*l->parent_joint)) ++on;
        if (on == movable) tip = p.back();
      }
      // Past the last movable joint, follow fixed (or locked) joints while the chain does
      // not branch: a flange or tool frame at the end is the end of the arm.
      while (tip && tip->child_joints.size() == 1)
        tip = model_.getLink(tip->child_joints[0]->child_link_name);
      if (!tip)
        throw InputError(opt_.spec_file, opt_.tip_line, "robot.tip",
                         "the URDF has movable joints on more than one branch; choose the arm's "
                         "end link with robot.tip (candidates: " + candidate_tips() +
                             ") and lock the joints off it with robot.locked");
    }
    return path_to(tip);
  }

  std::vector<urdf::LinkConstSharedPtr> path_to(urdf::LinkConstSharedPtr l) const {
    std::vector<urdf::LinkConstSharedPtr> p;
    for (; l; l = l->getParent()) p.insert(p.begin(), l);
    return p;
  }

  /// Leaf links whose path from the root has a movable joint.
  std::string candidate_tips() const {
    std::string out;
    for (const auto& [n, l] : model_.links_) {
      if (!l->child_joints.empty()) continue;
      bool movable = false;
      for (auto p = l; p; p = p->getParent())
        if (p->parent_joint && effective_movable(*p->parent_joint)) movable = true;
      if (movable) out += (out.empty() ? "" : ", ") + n;
    }
    return out.empty() ? "none" : out;
  }

  /// Child frame in the parent link's frame with the joint at its locked value (or 0).
  Transform joint_transform(const Joint& j) const {
    Transform t = to_transform(j.parent_to_joint_origin_transform);
    auto it = locks_.find(j.name);
    if (it == locks_.end()) return t;
    const Vec3 axis = Vec3(j.axis.x, j.axis.y, j.axis.z).normalized();
    Transform m;
    if (j.type == Joint::PRISMATIC)
      m.p = it->second * axis;
    else
      m.R = Eigen::AngleAxisd(it->second, axis).toRotationMatrix();
    return t * m;
  }

  /// Adds link `l`'s inertial (l's frame is `frame` in the current body frame).
  void merge_link(const urdf::Link& l, const Transform& frame) {
    if (!l.inertial || (l.inertial->mass == 0.0 && l.inertial->ixx == 0.0 &&
                        l.inertial->iyy == 0.0 && l.inertial->izz == 0.0))
      return;
    const urdf::Inertial& in = *l.inertial;
    Mat3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Transform io = frame * to_transform(in.origin);
    merge_rigid(r_.bodies.back(), in.mass, io.p, io.R * I * io.R.transpose());
    check_plausible(l, I, in.mass, to_transform(in.origin).p);
  }

  /// A warning when the radius of gyration exceeds twice the link's extent estimated from
  /// its centre of mass and child joints (+ 0.1 m for what lies beyond them).
  void check_plausible(const urdf::Link& l, const Mat3& I, double m, const Vec3& com) {
    if (!(m > 0)) return;
    double extent = com.norm();
    for (const auto& j : l.child_joints)
      extent = std::max(extent, (to_transform(j->parent_to_joint_origin_transform).p - com).norm());
    extent += 0.1;
    const double rg = std::sqrt(Eigen::SelfAdjointEigenSolver<Mat3>(I).eigenvalues()(2) / m);
    if (rg > 2 * extent) {
      const urdf_detail::XmlLink* x = xml_.link(l.name);
      r_.warnings.push_back(path_ + ":" + std::to_string(x ? x->inertial_line : 0) + ": link '" +
                            l.name + "' inertia: implausible: radius of gyration " + g(rg) +
                            " m for " + g(m) + " kg, more than twice the link's extent (" +
                            g(extent) + " m, from its centre of mass and joints)");
    }
  }

  /// Merges the links rigidly attached to `l` (frame `frame` in the current body) that
  /// are not `next` (the path's next link), recursively.
  void merge_off_path(const urdf::Link& l, const Transform& frame, const urdf::Link* next,
                      const std::string& tip) {
    for (const auto& j : l.child_joints) {
      urdf::LinkConstSharedPtr c = model_.getLink(j->child_link_name);
      if (c.get() == next) continue;
      if (effective_movable(*j))
        throw InputError(path_, joint_line(j->name), "joint '" + j->name + "'",
                         "is movable but not on the chain from the root to '" + tip +
                             "'; lock it in the spec (robot.locked: {" + j->name +
                             ": value}) or choose another robot.tip");
      const Transform cf = frame * joint_transform(*j);
      note_merge(*c, *j);
      merge_link(*c, cf);
      merge_off_path(*c, cf, nullptr, tip);
    }
  }

  void note_merge(const urdf::Link& c, const Joint& j) {
    const double m = c.inertial ? c.inertial->mass : 0.0;
    const std::string how = locks_.count(j.name) ? "locked joint '" + j.name + "' at " +
                                                       g(locks_.at(j.name))
                                                 : "fixed joint '" + j.name + "'";
    const std::string into = r_.bodies.empty() ? "the base (it does not move)"
                                               : "body '" + r_.bodies.back().name + "'";
    r_.load_notes.push_back("link '" + c.name + "' (" + g(m) + " kg) merged into " + into +
                            " by " + how);
    if (!r_.urdf_source.empty()) r_.urdf_source.back().merged.push_back(c.name + " (" + g(m) + " kg, " + how + ")");
  }

  void walk(const std::vector<urdf::LinkConstSharedPtr>& path) {
    r_.name = model_.getName();
    const std::string tip = path.back()->name;
    Transform acc;  // current body frame (or the root frame) -> current link frame
    for (size_t k = 0; k < path.size(); ++k) {
      const urdf::Link& link = *path[k];
      const urdf::Link* next = k + 1 < path.size() ? path[k + 1].get() : nullptr;
      if (k > 0) {
        const Joint& j = *link.parent_joint;
        if (effective_movable(j)) {
          add_body(j, link, acc);
          acc = frame_after_joint_;
        } else {
          acc = acc * joint_transform(j);
          note_merge(link, j);
        }
      }
      if (!r_.bodies.empty()) {
        merge_link(link, acc);
        merge_off_path(link, acc, next, tip);
      } else {
        for (const auto& j : link.child_joints) {  // before the first joint: only check
          urdf::LinkConstSharedPtr c = model_.getLink(j->child_link_name);
          if (c.get() != next && subtree_movable(*c, *j))
            throw InputError(path_, joint_line(j->name), "joint '" + j->name + "'",
                             "is movable but not on the chain from the root to '" + tip +
                                 "'; lock it in the spec (robot.locked) or choose another robot.tip");
        }
      }
    }
    if (r_.bodies.empty())
      throw InputError(opt_.spec_file, opt_.tip_line, "robot.tip",
                       "the chain from the root to '" + tip + "' has no movable joint");
    r_.tool = acc;
    // The merged mass properties in each URDF link's own frame: x_link = Q x_body.
    for (size_t i = 0; i < r_.bodies.size(); ++i) {
      const Mat3& Q = link_axes_[i];
      UrdfBodySource& src = r_.urdf_source[i];
      src.merged_mass = r_.bodies[i].mass;
      src.merged_com = Q * r_.bodies[i].com;
      src.merged_inertia = Q * r_.bodies[i].inertia * Q.transpose();
    }
  }

  /// The joint and link as the file writes them: urdfdom's numbers as parsed, the rpy angles
  /// from the XML (urdfdom keeps a quaternion, and rpy near a pitch of pi/2 does not survive it).
  UrdfBodySource source_of(const Joint& j, const urdf::Link& child) const {
    UrdfBodySource s;
    s.joint = j.name, s.link = child.name;
    const urdf::Pose& o = j.parent_to_joint_origin_transform;
    s.origin_xyz = Vec3(o.position.x, o.position.y, o.position.z);
    if (const urdf_detail::XmlJoint* x = xml_.joint(j.name)) s.origin_rpy = x->origin_rpy;
    s.axis = Vec3(j.axis.x, j.axis.y, j.axis.z);
    if (child.inertial) {
      const urdf::Inertial& in = *child.inertial;
      s.has_inertial = true;
      s.mass = in.mass;
      s.com_xyz = Vec3(in.origin.position.x, in.origin.position.y, in.origin.position.z);
      if (const urdf_detail::XmlLink* x = xml_.link(child.name)) s.com_rpy = x->inertial_rpy;
      s.inertia = {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
    }
    return s;
  }

  bool subtree_movable(const urdf::Link& c, const Joint& j) const {
    if (effective_movable(j)) return true;
    for (const auto& cj : c.child_joints)
      if (subtree_movable(*model_.getLink(cj->child_link_name), *cj)) return true;
    return false;
  }

  void add_body(const Joint& j, const urdf::Link& child, const Transform& acc) {
    if (j.type == Joint::PRISMATIC)
      throw InputError(path_, joint_line(j.name), "joint '" + j.name + "'",
                       "a prismatic joint on the arm's chain is not supported (the engine "
                       "models revolute chains); lock it in the spec (robot.locked)");
    if (static_cast<int>(r_.bodies.size()) >= kMaxDof)
      throw InputError(path_, joint_line(j.name), "joint '" + j.name + "'",
                       "more than " + std::to_string(kMaxDof) + " movable joints on the chain");
    Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
    if (axis.norm() < 1e-12)
      throw InputError(path_, joint_line(j.name), "joint '" + j.name + "' axis", "is zero");
    axis.normalize();
    // The engine turns every joint about its body z axis: rotate the joint frame by Q
    // (z -> axis); the child link frame is then Q^T in the new body frame.
    Transform Q;
    Q.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis).toRotationMatrix();
    Body b;
    b.name = child.name;
    b.placement = acc * to_transform(j.parent_to_joint_origin_transform) * Q;
    if (j.dynamics) b.viscous = j.dynamics->damping, b.coulomb = j.dynamics->friction;
    if (const urdf_detail::XmlJoint* x = xml_.joint(j.name); x && x->has_rotor)
      b.armature = x->rotor_inertia * x->gear_ratio * x->gear_ratio;  // J_m G^2
    r_.bodies.push_back(b);
    r_.urdf_source.push_back(source_of(j, child));
    link_axes_.push_back(Q.R);
    frame_after_joint_ = Transform{};
    frame_after_joint_.R = Q.R.transpose();
    const bool limited = j.type == Joint::REVOLUTE && j.limits;
    r_.q_min.push_back(limited ? j.limits->lower : -kInf);
    r_.q_max.push_back(limited ? j.limits->upper : kInf);
    r_.torque_limit.push_back(j.limits && j.limits->effort > 0 ? j.limits->effort : kInf);
    r_.qd_limit.push_back(j.limits && j.limits->velocity > 0 ? j.limits->velocity : kInf);
    r_.joint_names.push_back(j.name);
  }

  const std::string& path_;
  const urdf::ModelInterface& model_;
  const urdf_detail::XmlIndex& xml_;
  const UrdfOptions& opt_;
  std::map<std::string, double> locks_;
  RobotDescription r_;
  Transform frame_after_joint_;
  std::vector<Mat3> link_axes_;  // per body: Q, the URDF link's axes in the body frame's
};

}  // namespace

RobotDescription load_urdf(const std::string& urdf_path, const std::string& origin_file,
                           int origin_line, const UrdfOptions& options) {
  auto fail = [&](const std::string& msg) -> void {
    throw InputError(origin_file, origin_line, "robot.urdf", urdf_path + ": " + msg);
  };
  std::ifstream in(urdf_path);
  if (!in) fail("cannot open the URDF file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  urdf_detail::XmlIndex xml;
  try {
    xml = urdf_detail::read_urdf_xml(text, urdf_path);
  } catch (const InputError& e) {
    if (e.field() != "XML") throw;
    fail("is not a valid URDF (" + std::string(e.what()) + ")");
  }
  urdf::ModelInterfaceSharedPtr model;
  std::string urdfdom_error;
  {
    Capture capture;
    model = urdf::parseURDF(text);
    urdfdom_error = capture.first_error;
  }
  if (!model)
    fail("is not a valid URDF (urdfdom: " +
         (urdfdom_error.empty() ? std::string("could not parse it") : urdfdom_error) + ")");
  if (!model->getRoot()) fail("has no root link");
  UrdfOptions opt = options;
  if (opt.spec_file.empty()) opt.spec_file = origin_file, opt.tip_line = origin_line;
  return Loader(urdf_path, *model, xml, opt).run();
}

}  // namespace cdcsynth
