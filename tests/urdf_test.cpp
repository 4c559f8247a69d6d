// URDF loading: fixed joints and links off the chain merged (hand-computed mass
// properties; the same robot with and without fixed frames), the tip and its error,
// locked joints, mimic joints, and the checks on a file's values (file:line: element).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

using namespace cdcsynth;

namespace {

/// Writes `urdf` and a spec naming it (with `robot_extra` lines under robot:) to a fresh
/// folder; returns the spec's path.
std::string write_case(const std::string& name, const std::string& urdf,
                       const std::string& robot_extra = "") {
  const std::string dir = test::temp_dir("urdf_" + name);
  std::ofstream(dir + "/r.urdf") << urdf;
  std::ofstream(dir + "/s.yaml") << "name: " << name << "\nrobot:\n  urdf: r.urdf\n" << robot_extra;
  return dir + "/s.yaml";
}

std::string inertial(double m, const std::string& xyz, const std::string& I) {
  return "<inertial><origin xyz=\"" + xyz + "\" rpy=\"0 0 0\"/><mass value=\"" +
         std::to_string(m) + "\"/><inertia " + I + "/></inertial>";
}

std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& xyz = "0 0 0",
                  const std::string& rpy = "0 0 0", const std::string& axis = "0 0 1",
                  const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy +
         "\"/><axis xyz=\"" + axis + "\"/>" + extra + "</joint>\n";
}

std::string message_of(const std::string& spec) {
  try {
    load_spec(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Link 1 (2 kg at (0.1, 0, 0), diag(0.01, 0.02, 0.03)) carries, by a fixed joint at
// (0.3, 0, 0) turned 90 degrees about z, link 1b (1 kg at (0, 0.05, 0) of its own frame,
// diag(0.004, 0.005, 0.006)). By hand: 1b's centre is at (0.3 - 0.05, 0, 0) = (0.25, 0, 0),
// the merged centre at (2 * 0.1 + 0.25) / 3 = 0.15; about it 1b's rotated inertia is
// diag(0.005, 0.004, 0.006), and the shifts are 2 * 0.05^2 and 1 * 0.1^2 on y and z:
// diag(0.015, 0.039, 0.051).
const std::string kMerged =
    "<robot name=\"m\"><link name=\"base\"/><link name=\"l1\">" +
    inertial(2, "0.1 0 0", "ixx=\"0.01\" iyy=\"0.02\" izz=\"0.03\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") +
    "</link><link name=\"l1b\">" +
    inertial(1, "0 0.05 0", "ixx=\"0.004\" iyy=\"0.005\" izz=\"0.006\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") +
    "</link>\n" + joint("j1", "continuous", "base", "l1") +
    joint("f1", "fixed", "l1", "l1b", "0.3 0 0", "0 0 1.5707963267948966") + "</robot>\n";

TEST(Urdf, FixedJointMergesMassCentreAndInertiaAsComputedByHand) {
  const Spec s = load_spec(write_case("merged", kMerged));
  ASSERT_EQ(s.dof(), 1);
  const Body& b = s.robot.bodies[0];
  EXPECT_NEAR(b.mass, 3.0, 1e-15);
  EXPECT_LT((b.com - Vec3(0.15, 0, 0)).norm(), 1e-15);
  Mat3 expected = Vec3(0.015, 0.039, 0.051).asDiagonal();
  EXPECT_LT((b.inertia - expected).cwiseAbs().maxCoeff(), 1e-15) << b.inertia;
  ASSERT_EQ(s.robot.load_notes.size(), 1u);
  EXPECT_NE(s.robot.load_notes[0].find("link 'l1b' (1 kg) merged into body 'l1' by fixed joint 'f1'"),
            std::string::npos) << s.robot.load_notes[0];
}

/// A 3-joint chain with general axes and offsets; `split` adds what must not change the
/// dynamics: each joint origin split into a fixed joint to a massless frame and the rest,
/// each link's mass halved onto a fixed child at the same centre, and massless leaf frames.
std::string chain(bool split) {
  const char* I[3] = {"ixx=\"0.02\" iyy=\"0.03\" izz=\"0.025\" ixy=\"0.001\" ixz=\"-0.002\" iyz=\"0.003\"",
                      "ixx=\"0.05\" iyy=\"0.04\" izz=\"0.02\" ixy=\"0.002\" ixz=\"0.001\" iyz=\"-0.001\"",
                      "ixx=\"0.01\" iyy=\"0.012\" izz=\"0.008\" ixy=\"0\" ixz=\"0.0005\" iyz=\"0\""};
  const char* Ih[3] = {"ixx=\"0.01\" iyy=\"0.015\" izz=\"0.0125\" ixy=\"0.0005\" ixz=\"-0.001\" iyz=\"0.0015\"",
                       "ixx=\"0.025\" iyy=\"0.02\" izz=\"0.01\" ixy=\"0.001\" ixz=\"0.0005\" iyz=\"-0.0005\"",
                       "ixx=\"0.005\" iyy=\"0.006\" izz=\"0.004\" ixy=\"0\" ixz=\"0.00025\" iyz=\"0\""};
  const double m[3] = {3.0, 2.0, 1.0};
  const char* com[3] = {"0.01 0.02 0.1", "0.2 -0.01 0.03", "0.05 0.05 0.02"};
  const char* xyz[3] = {"0 0 0.3", "0.1 0.05 0.2", "0.4 0 -0.02"};
  const char* rpy[3] = {"0 0 0", "0.3 -1.2 0.5", "1.5707963267948966 0 0.2"};
  const char* axis[3] = {"0 0 1", "0 1 0", "0.6 0 0.8"};
  std::string u = "<robot name=\"c\"><link name=\"base\"/>\n";
  std::string parent = "base";
  for (int i = 0; i < 3; ++i) {
    const std::string l = "l" + std::to_string(i + 1), j = "j" + std::to_string(i + 1);
    if (split) {
      u += "<link name=\"" + l + "_frame\"/>\n";
      u += joint(j + "_pre", "fixed", parent, l + "_frame", xyz[i], rpy[i]);
      u += joint(j, "revolute", l + "_frame", l, "0 0 0", "0 0 0", axis[i],
                 "<limit lower=\"-3\" upper=\"3\" effort=\"50\" velocity=\"2\"/>");
      u += "<link name=\"" + l + "\">" + inertial(m[i] / 2, com[i], Ih[i]) + "</link>\n";
      u += "<link name=\"" + l + "_half\">" + inertial(m[i] / 2, com[i], Ih[i]) + "</link>\n";
      u += joint(j + "_half", "fixed", l, l + "_half");
      u += "<link name=\"" + l + "_marker\"/>\n" + joint(j + "_marker", "fixed", l, l + "_marker", "0.1 0.2 0.3");
    } else {
      u += joint(j, "revolute", parent, l, xyz[i], rpy[i], axis[i],
                 "<limit lower=\"-3\" upper=\"3\" effort=\"50\" velocity=\"2\"/>");
      u += "<link name=\"" + l + "\">" + inertial(m[i], com[i], I[i]) + "</link>\n";
    }
    parent = l;
  }
  return u + "</robot>\n";
}

TEST(Urdf, FixedFramesAndSplitLinksGiveIdenticalDynamics) {
  const Spec a = load_spec(write_case("plain", chain(false)));
  const Spec b = load_spec(write_case("split", chain(true), "  tip: l3\n"));
  ASSERT_EQ(a.dof(), 3);
  ASSERT_EQ(b.dof(), 3);
  const Model ma = build_model(a.robot), mb = build_model(b.robot);
  Data da(3), db(3);
  std::mt19937 rng(11);
  for (int k = 0; k < 20; ++k) {
    const VecN q = test::random_vec(rng, 3, 3.0), v = test::random_vec(rng, 3, 2.0);
    EXPECT_LT((mass_matrix(ma, da, q) - mass_matrix(mb, db, q)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((bias_torque(ma, da, q, v) - bias_torque(mb, db, q, v)).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_EQ(b.robot.joint_names, (std::vector<std::string>{"j1", "j2", "j3"}));
}

TEST(Urdf, DefaultTipIsTheEndOfTheOnlyMovableChain) {
  // The UR5 as published: the chain ends in wrist_3_link (its fixed frames ee_link and tool0
  // merged into it); with tip: tool0 the tool frame is tool0's.
  const std::string ur5 = test::source_path("specs/urdf/ur5_robot.urdf");
  const RobotDescription d = load_urdf(ur5, "spec", 1);
  EXPECT_EQ(d.dof(), 6);
  EXPECT_EQ(d.bodies.back().name, "wrist_3_link");
  EXPECT_LT(d.tool.p.norm(), 1e-15);
  UrdfOptions o;
  o.tip = "tool0";
  const RobotDescription t = load_urdf(ur5, "spec", 1, o);
  EXPECT_NEAR(t.tool.p.norm(), 0.0823, 1e-15);  // wrist_3_link-tool0_fixed_joint
  EXPECT_EQ(t.bodies.back().mass, d.bodies.back().mass);
}

std::string two_branches(bool mimic) {
  return "<robot name=\"y\"><link name=\"base\"/><link name=\"a\">" +
    inertial(1, "0 0 0.1", "ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") +
    "</link><link name=\"left\">" +
    inertial(0.5, "0 0.1 0", "ixx=\"0.001\" iyy=\"0.001\" izz=\"0.001\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") +
    "</link><link name=\"right\">" +
    inertial(0.5, "0 -0.1 0", "ixx=\"0.001\" iyy=\"0.001\" izz=\"0.001\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") +
    "</link>\n" + joint("ja", "continuous", "base", "a") +
    joint("jl", "prismatic", "a", "left", "0 0 0.2", "0 0 0", "0 1 0",
          "<limit lower=\"0\" upper=\"0.04\" effort=\"20\" velocity=\"0.2\"/>") +
    joint("jr", "prismatic", "a", "right", "0 0 0.2", "0 0 0", "0 -1 0",
          std::string("<limit lower=\"0\" upper=\"0.04\" effort=\"20\" velocity=\"0.2\"/>") +
              (mimic ? "<mimic joint=\"jl\"/>" : "")) +
    "</robot>\n";
}
const std::string kTwoBranches = two_branches(true);

TEST(Urdf, TwoMovableBranchesNeedATipAndLocks) {
  const std::string msg = message_of(write_case("branches", kTwoBranches));
  // With the mimic joint: that it is coupled; without it: that the tip is ambiguous.
  EXPECT_NE(msg.find("r.urdf:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("joint 'jr' mimic: a mimic joint (coupled to 'jl') is not modelled; lock it"),
            std::string::npos) << msg;
  const std::string msg2 = message_of(write_case("branches2", two_branches(false)));
  EXPECT_NE(msg2.find("s.yaml:3: robot.tip: the URDF has movable joints on more than one branch"),
            std::string::npos) << msg2;
  EXPECT_NE(msg2.find("candidates: left, right"), std::string::npos) << msg2;
  const std::string msg3 = message_of(write_case("branches3", two_branches(false), "  tip: hand\n"));
  EXPECT_NE(msg3.find("robot.tip: the URDF has no link 'hand'"), std::string::npos) << msg3;
}

TEST(Urdf, LockedJointsAreFixedAtTheirValueAndMerged) {
  // Both fingers locked 0.03 m open: each finger's centre moves 0.03 m along its axis, so
  // the merged centre is (1 * (0, 0, 0.1) + 0.5 * (0, 0.13, 0.2) + 0.5 * (0, -0.13, 0.2)) / 2.
  const Spec s = load_spec(write_case("locked", kTwoBranches, "  locked: {jl: 0.03, jr: 0.03}\n"));
  ASSERT_EQ(s.dof(), 1);
  const Body& b = s.robot.bodies[0];
  EXPECT_NEAR(b.mass, 2.0, 1e-15);
  EXPECT_LT((b.com - Vec3(0, 0, 0.15)).norm(), 1e-15) << b.com.transpose();
  // I_xx about the merged centre: 3 * 0.01 / 3 ... by hand: 0.01 + 0.001 + 0.001 plus the
  // shifts 1 * 0.05^2 + 2 * 0.5 * (0.13^2 + 0.05^2).
  EXPECT_NEAR(b.inertia(0, 0), 0.012 + 0.0025 + (0.0169 + 0.0025), 1e-15);
  // A locked value outside the limits, and a lock on a joint that does not exist.
  EXPECT_NE(message_of(write_case("lockbad", kTwoBranches, "  locked: {jl: 0.05, jr: 0}\n"))
                .find("s.yaml:4: robot.locked.jl: 0.05 lies outside the joint's limits [0, 0.04]"),
            std::string::npos);
  EXPECT_NE(message_of(write_case("locknone", kTwoBranches, "  locked: {jx: 0}\n"))
                .find("robot.locked.jx: the URDF has no joint of that name; its movable joints:"),
            std::string::npos);
}

std::string one_link(const std::string& mass, const std::string& I, const std::string& limit) {
  return "<robot name=\"v\">\n<link name=\"base\"/>\n<link name=\"l\">\n<inertial>\n<mass value=\"" +
         mass + "\"/>\n<inertia " + I + "/>\n</inertial>\n</link>\n<joint name=\"j\" type=\"revolute\">\n"
         "<parent link=\"base\"/><child link=\"l\"/><axis xyz=\"0 0 1\"/>\n<limit " + limit +
         "/>\n</joint>\n</robot>\n";
}
const std::string kI = "ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"";
const std::string kLim = "lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"";

TEST(Urdf, NonPhysicalValuesAreRefusedWithFileAndLine) {
  EXPECT_EQ(message_of(write_case("ok", one_link("1", kI, kLim))), "(accepted)");
  struct Case {
    std::string name, urdf, expected;
  } cases[] = {
      {"nanmass", one_link("nan", kI, kLim), "r.urdf:5: link 'l' inertial mass value: 'nan' is not a finite number"},
      {"infmass", one_link("inf", kI, kLim), "r.urdf:5: link 'l' inertial mass value: 'inf' is not a finite number"},
      {"negmass", one_link("-1", kI, kLim), "r.urdf:5: link 'l' inertial mass value: -1 kg is negative"},
      {"negI", one_link("1", "ixx=\"-0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"", kLim),
       "r.urdf:6: link 'l' inertial inertia: is not positive semi-definite"},
      {"triangle", one_link("1", "ixx=\"0.01\" iyy=\"0.01\" izz=\"0.03\" ixy=\"0\" ixz=\"0\" iyz=\"0\"", kLim),
       "r.urdf:6: link 'l' inertial inertia: breaks the triangle inequality"},
      {"inverted", one_link("1", kI, "lower=\"1\" upper=\"-1\" effort=\"10\" velocity=\"1\""),
       "r.urdf:11: joint 'j' limit: lower 1 > upper -1"},
  };
  for (const Case& c : cases) {
    const std::string msg = message_of(write_case(c.name, c.urdf));
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << msg;
  }
}

TEST(Urdf, CommandLineExitsTwoOnABadUrdfAndPrintsNoUrdfdomNoise) {
  const std::string spec = write_case("cli_nan", one_link("nan", kI, kLim));
  const auto r = test::run_cli("dynamics " + spec);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("r.urdf:5: link 'l' inertial mass value:"), std::string::npos) << r.out;
  // urdfdom's own parser error (an unknown joint type) becomes one message, not console lines.
  const std::string bad = write_case("cli_type", one_link("1", kI, kLim).replace(
                                                     one_link("1", kI, kLim).find("revolute"), 8, "helical"));
  const auto r2 = test::run_cli("dynamics " + bad);
  EXPECT_EQ(r2.exit_code, 2) << r2.out;
  EXPECT_NE(r2.out.find("is not a valid URDF (urdfdom: "), std::string::npos) << r2.out;
  EXPECT_EQ(r2.out.find("Error:"), std::string::npos) << r2.out;  // console_bridge's prefix
}

TEST(Urdf, ImplausibleInertiaIsAWarningNotAnError) {
  // The published UR5's wrists: 1.219 kg with I = 0.219 kg m^2, radius of gyration 0.42 m.
  const RobotDescription d = load_urdf(test::source_path("specs/urdf/ur5_robot.urdf"), "spec", 1);
  int wrists = 0;
  for (const std::string& w : d.warnings) wrists += w.find("wrist_") != std::string::npos;
  EXPECT_EQ(wrists, 3);
  for (const std::string& w : d.warnings) EXPECT_EQ(w.find("upper_arm"), std::string::npos) << w;
}

// The payload as a body: 2 kg, centre (0.02, -0.01, 0.03) m in the tool frame, an inertia
// with a product term, on a tool frame that is turned and offset; against the same URDF
// with the payload written as a link on a fixed joint at the tool frame.
std::string tool_chain(const std::string& payload_link) {
  return "<robot name=\"p\"><link name=\"base\"/><link name=\"l1\">" +
         inertial(2, "0 0 0.2", "ixx=\"0.02\" iyy=\"0.02\" izz=\"0.004\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") +
         "</link><link name=\"l2\">" +
         inertial(1, "0.15 0 0", "ixx=\"0.001\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"") +
         "</link><link name=\"tool\"/>\n" + joint("j1", "continuous", "base", "l1") +
         joint("j2", "continuous", "l1", "l2", "0 0 0.4", "1.5707963267948966 0 0", "0 0 1") +
         joint("t", "fixed", "l2", "tool", "0.3 0.02 0", "0.3 0.2 0.1") + payload_link + "</robot>\n";
}

TEST(Urdf, PayloadBodyEqualsThePayloadWrittenAsALink) {
  const std::string I = "ixx=\"0.004\" iyy=\"0.005\" izz=\"0.006\" ixy=\"0.0005\" ixz=\"0\" iyz=\"0\"";
  const Spec a = load_spec(write_case(
      "payload_body", tool_chain(""),
      "  tip: tool\nuncertainty:\n  payload: {mass: [0, 2], com: [0.02, -0.01, 0.03],"
      " inertia: [0.004, 0.005, 0.006, 0.0005, 0, 0]}\n"));
  const Spec b = load_spec(write_case(
      "payload_link",
      tool_chain("<link name=\"load\">" + inertial(2, "0.02 -0.01 0.03", I) + "</link>\n" +
                 joint("tl", "fixed", "tool", "load")),
      "  tip: tool\n"));
  const Model ma = build_model(perturbed(a.robot, a.uncertainty, PlantPoint{{}, 2.0}));
  const Model mb = build_model(b.robot);
  Data da(2), db(2);
  std::mt19937 rng(13);
  for (int k = 0; k < 10; ++k) {
    const VecN q = test::random_vec(rng, 2, 3.0), v = test::random_vec(rng, 2, 2.0);
    EXPECT_LT((mass_matrix(ma, da, q) - mass_matrix(mb, db, q)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((bias_torque(ma, da, q, v) - bias_torque(mb, db, q, v)).cwiseAbs().maxCoeff(), 1e-12);
  }
  // Half the mass: half the inertia (the same shape), the same centre.
  const Spec c = load_spec(write_case(
      "payload_half",
      tool_chain("<link name=\"load\">" +
                 inertial(1, "0.02 -0.01 0.03",
                          "ixx=\"0.002\" iyy=\"0.0025\" izz=\"0.003\" ixy=\"0.00025\" ixz=\"0\" iyz=\"0\"") +
                 "</link>\n" + joint("tl", "fixed", "tool", "load")),
      "  tip: tool\n"));
  const Model mh = build_model(perturbed(a.robot, a.uncertainty, PlantPoint{{}, 1.0}));
  const Model mc = build_model(c.robot);
  const VecN q = test::random_vec(rng, 2, 3.0);
  EXPECT_LT((mass_matrix(mh, da, q) - mass_matrix(mc, db, q)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Urdf, PostureOutsideTheJointLimitsIsAnInputError) {
  // Drake's Panda: joint 4 must stay in [-3.0718, -0.0698] rad, so standing still at q = 0
  // (no trajectory) is impossible; so is a trajectory ending past joint 6's upper limit.
  const std::string panda = test::source_path("specs/urdf/panda_arm.urdf");
  const std::string dir = test::temp_dir("limits_input");
  std::ofstream(dir + "/a.yaml") << "name: a\nrobot:\n  urdf: " << panda << "\n";
  const std::string m1 = message_of(dir + "/a.yaml");
  EXPECT_NE(m1.find("a.yaml:3: robot: joint 4 (panda_joint4) at t = 0 s (no trajectory given"),
            std::string::npos) << m1;
  EXPECT_NE(m1.find("q = 0 rad is outside its limits [-3.0718, -0.0698] rad"), std::string::npos) << m1;
  std::ofstream(dir + "/b.yaml")
      << "name: b\nrobot:\n  urdf: " << panda << "\ntrajectory:\n  q_init: [0, 0, 0, -1, 0, 1, 0]\n"
      << "  q_final: [0, 0, 0, -1, 0, 3.9, 0]\n  duration: 3s\n";
  const std::string m2 = message_of(dir + "/b.yaml");
  EXPECT_NE(m2.find("b.yaml:6: trajectory.q_final: joint 6 (panda_joint6) at t = 3 s (trajectory end): "
                    "q = 3.9 rad is outside its limits [-0.0175, 3.7525] rad"),
            std::string::npos) << m2;
  const auto r = test::run_cli("analyze " + dir + "/b.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  // A CSV trajectory whose middle row leaves joint 6's range.
  std::ofstream(dir + "/t.csv") << "t,q1,q2,q3,q4,q5,q6,q7\n0,0,0,0,-1,0,1,0\n1,0,0,0,-1,0,3.9,0\n"
                                   "2,0,0,0,-1,0,1,0\n";
  std::ofstream(dir + "/c.yaml") << "name: c\nrobot:\n  urdf: " << panda
                                 << "\ntrajectory:\n  type: csv\n  file: t.csv\n";
  const std::string m3 = message_of(dir + "/c.yaml");
  EXPECT_NE(m3.find("c.yaml:6: trajectory.file: joint 6 (panda_joint6) at t = "), std::string::npos) << m3;
  EXPECT_NE(m3.find("t = 1 s (CSV trajectory row): q = 3.9 rad"), std::string::npos) << m3;
}

TEST(Urdf, DrakeIiwaAsPublished) {
  // Drake's iiwa14: fixed base and end frames (two on link 7: a branch, so the default tip
  // is iiwa_link_7), <dynamics damping="0.5"/> on every joint, rotor inertias x gear 160^2.
  const RobotDescription d =
      load_urdf(test::source_path("specs/urdf/iiwa14_no_collision.urdf"), "spec", 1);
  ASSERT_EQ(d.dof(), 7);
  EXPECT_EQ(d.bodies.back().name, "iiwa_link_7");
  EXPECT_EQ(d.bodies[0].armature, 0.0001321 * 160.0 * 160.0);
  EXPECT_EQ(d.bodies[6].armature, 0.0000454 * 160.0 * 160.0);
  for (const Body& b : d.bodies) EXPECT_EQ(b.viscous, 0.5);
  EXPECT_EQ(d.torque_limit[0], 320.0);
  EXPECT_NEAR(d.qd_limit[6], 2.356194490192345, 1e-15);
  UrdfOptions o;
  o.tip = "iiwa_link_ee";
  EXPECT_NEAR(load_urdf(test::source_path("specs/urdf/iiwa14_no_collision.urdf"), "spec", 1, o).tool.p.norm(),
              0.045, 1e-15);
}

}  // namespace

// fuzz_urdf found it (tests/fuzz/regressions/urdf_two_parents_leak.urdf, the Panda with one
// child link renamed): a link with two parent joints made urdfdom leak its link tree; the
// structure is now checked before urdfdom parses the file. Under ASan (scripts/test --full)
// this test also fails on a leak.
TEST(Urdf, ALinkWithTwoParentsOrALoopIsRefusedBeforeUrdfdomParsesIt) {
  const std::string links = "<link name=\"base\"/>\n<link name=\"a\">" + inertial(1, "0 0 0", kI) +
                            "</link>\n<link name=\"b\">" + inertial(1, "0 0 0", kI) + "</link>\n";
  struct Case {
    std::string name, joints, expected;
  } cases[] = {
      {"two_parents", joint("j1", "revolute", "base", "a", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>") +
                          joint("j2", "revolute", "a", "b", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>") +
                          joint("j3", "revolute", "b", "a", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>"),
       "joint 'j3' child: link 'a' is already the child of joint 'j1'"},
      {"loop", joint("j2", "revolute", "a", "b", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>") +
                   joint("j3", "revolute", "b", "a", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>"),
       "closes a loop through link"},
      {"self", joint("j1", "revolute", "a", "a", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>"),
       "joint 'j1': has link 'a' as both parent and child"},
      {"missing", joint("j1", "revolute", "base", "c", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>"),
       "joint 'j1' child: names link 'c', which the file does not define"},
      {"twice", "<link name=\"a\"/>\n", "link 'a': is defined twice (first at line 3)"},
  };
  for (const Case& c : cases) {
    const std::string msg = message_of(write_case("tree_" + c.name,
                                                  "<robot name=\"t\">\n" + links + c.joints + "</robot>\n"));
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.find("urdfdom"), std::string::npos) << c.name << ": " << msg;
  }
  // The fuzzer's own input, as it found it.
  const std::string found = message_of(write_case(
      "tree_found", test::read_file(test::source_path("tests/fuzz/regressions/urdf_two_parents_leak.urdf"))));
  EXPECT_NE(found.find("link 'panda_link2' is already the child of joint"), std::string::npos) << found;
}

// A base link and one link "a" on revolute joint j1 (three lines from line 2 of the file):
// `in_link` goes inside <link name="a">, `xyz` is the joint's origin.
static std::string one_joint_arm(const std::string& in_link = "", const std::string& xyz = "0 0 0") {
  return "<link name=\"base\"/>\n<link name=\"a\">" + inertial(1, "0 0 0.1", kI) + in_link + "</link>\n" +
         joint("j1", "revolute", "base", "a", xyz, "0 0 0", "0 0 1", "<limit " + kLim + "/>");
}

// fuzz_urdf found it (CI, stop 27; tests/fuzz/regressions/urdf_percent_format.urdf is the same
// kind of input written by hand): urdfdom 3.0 prints some attribute values as the printf format
// itself, so a material named "%s%n" crashed it. Such a '%' is refused, with its line and
// attribute, before urdfdom sees the file; a mesh filename's URL escape is not printed by
// urdfdom and stays allowed.
TEST(Urdf, APercentSignUrdfdomWouldPrintAsAFormatIsRefusedBeforeItParses) {
  const std::string found = message_of(write_case(
      "percent_found", test::read_file(test::source_path("tests/fuzz/regressions/urdf_percent_format.urdf"))));
  EXPECT_NE(found.find("r.urdf:3: <material> name: '%s%s%s%s%s%s%s%s%n' contains '%'"), std::string::npos)
      << found;
  EXPECT_EQ(found.find("urdfdom:"), std::string::npos) << found;  // refused before urdfdom parsed it
  struct Case {
    std::string name, body, expected;
  } cases[] = {
      {"link_name", "<link name=\"base\"/>\n<link name=\"a%d\">" + inertial(1, "0 0 0.1", kI) + "</link>\n" +
                        joint("j1", "revolute", "base", "a%d", "0 0 0", "0 0 0", "0 0 1", "<limit " + kLim + "/>"),
       "r.urdf:3: <link> name: 'a%d' contains '%'"},
      {"origin", one_joint_arm("", "0 0 %x"),
       "r.urdf:4: <origin> xyz: '0 0 %x' contains '%'"},
  };
  for (const Case& c : cases) {
    const std::string msg = message_of(write_case("percent_" + c.name, "<robot name=\"t\">\n" + c.body + "</robot>\n"));
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << msg;
  }
  // A mesh file name with a URL escape loads: urdfdom only stores it.
  const std::string mesh =
      one_joint_arm("<visual><geometry><mesh filename=\"package://r/my%20arm.stl\"/></geometry></visual>");
  EXPECT_EQ(load_spec(write_case("percent_mesh", "<robot name=\"t\">\n" + mesh + "</robot>\n")).robot.dof(), 1);
}

// fuzz_urdf found it (tests/fuzz/regressions/urdf_cut_utf8_overflow.urdf, a URDF cut after
// the byte 0xD0): TinyXML 2.6 steps over a UTF-8 character's bytes without looking, so at the
// end of the text it read past the buffer (a heap overflow), and mid-file a cut character
// swallowed the characters after it (a Latin-1 'é' before "-->" would hide what follows the
// comment). Such bytes, and a zero byte, are refused with their line before TinyXML reads them.
TEST(Urdf, BytesTinyXmlCannotReadSafelyAreRefusedWithTheirLine) {
  const std::string found = message_of(write_case(
      "utf8_found", test::read_file(test::source_path("tests/fuzz/regressions/urdf_cut_utf8_overflow.urdf"))));
  EXPECT_NE(found.find("byte 0xD0 starts a 2-byte UTF-8 character that the file ends before completing"),
            std::string::npos) << found;
  const std::string body = one_joint_arm();
  const std::string latin1 = message_of(
      write_case("utf8_latin1", "<robot name=\"t\">\n<!-- caf\xE9-->\n" + body + "</robot>\n"));
  EXPECT_NE(latin1.find("r.urdf:2: XML: byte 0xE9 starts a 3-byte UTF-8 character that the file does not complete"),
            std::string::npos) << latin1;
  const std::string zero = message_of(
      write_case("utf8_zero", std::string("<robot name=\"t\">\n") + body + std::string(1, '\0') + "</robot>\n"));
  EXPECT_NE(zero.find("r.urdf:5: XML: a zero byte"), std::string::npos) << zero;
  // Valid UTF-8 (a comment with 'é' and '°') loads as before.
  EXPECT_EQ(load_spec(write_case("utf8_ok", "<robot name=\"t\">\n<!-- caf\xC3\xA9 90\xC2\xB0 -->\n" + body +
                                                "</robot>\n")).robot.dof(), 1);
}
