// URDF -> RobotDescription via urdfdom. The chain must be serial: from the root link,
// each link has at most one child joint. Revolute and continuous joints become bodies;
// fixed joints are merged into the body before them (their links' inertias added).
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <fstream>
#include <limits>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"

namespace cdcsynth {

namespace {

Transform to_transform(const urdf::Pose& pose) {
  Transform t;
  t.p = Vec3(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  t.R = q.normalized().toRotationMatrix();
  return t;
}

/// Adds a rigid body (mass m, centre c and inertia I about it, both in b's frame) to b.
void add_rigid(Body& b, double m, const Vec3& c, const Mat3& I) {
  if (m <= 0.0 && I.norm() == 0.0) return;
  const double mt = b.mass + m;
  const Vec3 ct = mt > 0 ? Vec3((b.mass * b.com + m * c) / mt) : b.com;
  auto shift = [](double mm, const Vec3& d) {
    return Mat3(mm * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()));
  };
  b.inertia = b.inertia + shift(b.mass, b.com - ct) + I + shift(m, c - ct);
  b.com = ct;
  b.mass = mt;
}

}  // namespace

RobotDescription load_urdf(const std::string& urdf_path, const std::string& origin_file,
                           int origin_line) {
  auto fail = [&](const std::string& msg) -> void {
    throw InputError(origin_file, origin_line, "robot.urdf", urdf_path + ": " + msg);
  };
  std::ifstream in(urdf_path);
  if (!in) fail("cannot open the URDF file");
  std::stringstream ss;
  ss << in.rdbuf();
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ss.str());
  if (!model) fail("is not a valid URDF (urdfdom could not parse it; check the XML and that every "
                   "link and joint is well formed)");
  urdf::LinkConstSharedPtr link = model->getRoot();
  if (!link) fail("has no root link");

  RobotDescription r;
  r.name = model->getName();
  Transform acc;  // current body frame (or base) -> current link frame
  const double inf = std::numeric_limits<double>::infinity();
  while (true) {
    if (link->child_joints.size() > 1)
      fail("link '" + link->name + "' has " + std::to_string(link->child_joints.size()) +
           " child joints; only a serial chain is supported");
    if (link->child_joints.empty()) break;
    const urdf::JointSharedPtr& j = link->child_joints[0];
    urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
    const Transform origin = to_transform(j->parent_to_joint_origin_transform);
    Transform child_frame;  // frame of `child` expressed in the (new) current body frame
    if (j->type == urdf::Joint::FIXED) {
      acc = acc * origin;
      child_frame = acc;
    } else if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      if (static_cast<int>(r.bodies.size()) >= kMaxDof)
        fail("more than " + std::to_string(kMaxDof) + " revolute joints");
      Vec3 axis(j->axis.x, j->axis.y, j->axis.z);
      if (axis.norm() < 1e-12) fail("joint '" + j->name + "' has a zero axis");
      axis.normalize();
      // The engine turns every joint about its body z axis: rotate the joint frame by Q
      // (z -> axis); the child link frame is then Q^T in the new body frame.
      Transform Q;
      Q.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis).toRotationMatrix();
      Body b;
      b.name = child->name;
      b.placement = acc * origin * Q;
      r.bodies.push_back(b);
      Transform Qt;
      Qt.R = Q.R.transpose();
      acc = Qt;
      child_frame = acc;
      const bool limited = j->type == urdf::Joint::REVOLUTE && j->limits;
      r.q_min.push_back(limited ? j->limits->lower : -inf);
      r.q_max.push_back(limited ? j->limits->upper : inf);
      r.torque_limit.push_back(j->limits && j->limits->effort > 0 ? j->limits->effort : inf);
    } else {
      fail("joint '" + j->name + "' is neither revolute, continuous nor fixed");
    }
    if (child->inertial && !r.bodies.empty()) {
      const urdf::Inertial& in = *child->inertial;
      if (in.mass < 0) fail("link '" + child->name + "' has a negative mass");
      Mat3 I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Transform io = child_frame * to_transform(in.origin);
      add_rigid(r.bodies.back(), in.mass, io.p, io.R * I * io.R.transpose());
    }
    link = child;
  }
  if (r.bodies.empty()) fail("has no revolute joint");
  r.tool = acc;
  return r;
}

}  // namespace cdcsynth
