// Velocity limits checked at input, and a URDF robot's own frames and inertias as the loader
// keeps them for the report (the UR5 of Gepetto/example-robot-data, as published).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

std::string message_of(const std::string& spec) {
  try {
    load_spec(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kPlanarYaml =
    "robot:\n"
    "  gravity: [0, -9.81, 0]\n"
    "  links:\n"
    "    - {a: 0.5, mass: 1.0, com: [-0.25, 0, 0], qd_limit: 1.0}\n"
    "    - {a: 0.5, mass: 1.0, com: [-0.25, 0, 0]}\n";

// Cycloidal: q'_d peaks at t = T/2 with 2|dq|/T; quintic with 15|dq|/(8T).
TEST(VelocityLimits, ProfilePeakAboveTheLimitIsAnInputError) {
  const std::string dir = temp_dir("qd_limits");
  std::ofstream(dir + "/a.yaml") << "name: a\n" << kPlanarYaml
                                 << "trajectory: {type: cycloidal, q_init: [0, 0], q_final: [1.2, 0], duration: 2s}\n";
  const std::string m = message_of(dir + "/a.yaml");
  EXPECT_NE(m.find("a.yaml:7: trajectory.duration: joint 1 (joint1) at t = 1 s: the cycloidal profile's q'_d = 1.2 "
                   "rad/s exceeds its velocity limit 1 rad/s; a duration of at least 2.4 s keeps it within"),
            std::string::npos) << m;
  // The same motion as a quintic peaks at 15 x 1.2 / 16 = 1.125 rad/s: still too fast.
  std::ofstream(dir + "/b.yaml") << "name: b\n" << kPlanarYaml
                                 << "trajectory: {type: quintic, q_init: [0, 0], q_final: [1.2, 0], duration: 2s}\n";
  EXPECT_NE(message_of(dir + "/b.yaml").find("quintic profile's q'_d = 1.125 rad/s"), std::string::npos);
  // Exactly at the limit is allowed (cycloidal 2 x 1 / 2 = 1 rad/s).
  std::ofstream(dir + "/c.yaml") << "name: c\n" << kPlanarYaml
                                 << "trajectory: {type: cycloidal, q_init: [0, 0], q_final: [1, 3], duration: 2s}\n";
  EXPECT_EQ(message_of(dir + "/c.yaml"), "(no error)");
  // robot.velocity_limits overrides per joint: joint 2's 3 rad/s now exceeds 2.
  std::ofstream(dir + "/d.yaml") << "name: d\n" << kPlanarYaml << "  velocity_limits: [1, 2]\n"
                                 << "trajectory: {type: cycloidal, q_init: [0, 0], q_final: [1, 3], duration: 2s}\n";
  EXPECT_NE(message_of(dir + "/d.yaml").find("joint 2 (joint2) at t = 1 s: the cycloidal profile's q'_d = 3 rad/s "
                                             "exceeds its velocity limit 2 rad/s"),
            std::string::npos) << message_of(dir + "/d.yaml");
  const RunResult r = run_cli("analyze " + dir + "/a.yaml --budget 100");
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

// The URDF's own <limit velocity>: the Panda's joint 1 allows 2.175 rad/s.
TEST(VelocityLimits, UrdfLimitAndCsvRows) {
  const std::string panda = source_path("specs/urdf/panda_arm.urdf");
  const std::string dir = temp_dir("qd_limits_urdf");
  std::ofstream(dir + "/a.yaml") << "name: a\nrobot:\n  urdf: " << panda
                                 << "\ntrajectory:\n  q_init: [0, 0, 0, -1, 0, 1, 0]\n"
                                    "  q_final: [2.2, 0, 0, -1, 0, 1, 0]\n  duration: 2s\n";
  EXPECT_NE(message_of(dir + "/a.yaml").find("joint 1 (panda_joint1) at t = 1 s: the cycloidal profile's q'_d = 2.2 "
                                             "rad/s exceeds its velocity limit 2.175 rad/s"),
            std::string::npos) << message_of(dir + "/a.yaml");
  // CSV: rows 1 s apart moving joint 1 by 2.5 rad: any curve through them reaches 2.5 rad/s.
  std::ofstream(dir + "/t.csv") << "t,q1,q2,q3,q4,q5,q6,q7\n0,0,0,0,-1,0,1,0\n1,0.5,0,0,-1,0,1,0\n"
                                   "2,-2,0,0,-1,0,1,0\n";
  std::ofstream(dir + "/c.yaml") << "name: c\nrobot:\n  urdf: " << panda << "\ntrajectory:\n  type: csv\n  file: t.csv\n";
  const std::string m = message_of(dir + "/c.yaml");
  EXPECT_NE(m.find("c.yaml:6: trajectory.file: joint 1 (panda_joint1) between t = 1 s and t = 2 s (CSV trajectory "
                   "rows): q'_d reaches 2.5 rad/s"),
            std::string::npos) << m;
  // initial_state.qd
  std::ofstream(dir + "/i.yaml") << "name: i\nrobot:\n  urdf: " << panda
                                 << "\ntrajectory:\n  q_init: [0, 0, 0, -1, 0, 1, 0]\n"
                                    "  q_final: [0, 0, 0, -1, 0, 1, 0]\ninitial_state:\n  qd: [0, 0, 0, 0, 0, 0, 3]\n";
  EXPECT_NE(message_of(dir + "/i.yaml").find("initial_state.qd: joint 7 (panda_joint7) at t = 0 s (initial_state): "
                                             "q' = 3 rad/s exceeds its velocity limit 2.61 rad/s"),
            std::string::npos) << message_of(dir + "/i.yaml");
}

// The UR5's numbers as the file writes them (specs/urdf/ur5_robot.urdf lines 61-115, 201-227),
// not the engine's rotated body frames.
TEST(UrdfSource, Ur5FramesAndInertiasAsInTheFile) {
  const Spec s = load_spec(source_path("specs/ur5.yaml"));
  const std::vector<UrdfBodySource>& u = s.robot.urdf_source;
  ASSERT_EQ(u.size(), 6u);
  EXPECT_EQ(u[0].joint, "shoulder_pan_joint");
  EXPECT_EQ(u[0].link, "shoulder_link");
  EXPECT_EQ(u[0].origin_xyz, Vec3(0.0, 0.0, 0.089159));
  EXPECT_EQ(u[0].origin_rpy, Vec3::Zero());
  EXPECT_EQ(u[0].axis, Vec3(0, 0, 1));
  EXPECT_EQ(u[0].mass, 3.7);
  EXPECT_EQ(u[0].inertia, (std::array<double, 6>{0.010267495893, 0.0, 0.0, 0.010267495893, 0.0, 0.00666}));
  // A pitch of 1.57079632679 (just below pi/2) read as written, not through a quaternion.
  EXPECT_EQ(u[1].joint, "shoulder_lift_joint");
  EXPECT_EQ(u[1].origin_rpy, Vec3(0.0, 1.57079632679, 0.0));
  EXPECT_EQ(u[1].origin_xyz, Vec3(0.0, 0.13585, 0.0));
  EXPECT_EQ(u[1].axis, Vec3(0, 1, 0));
  EXPECT_EQ(u[1].mass, 8.393);
  EXPECT_EQ(u[1].com_xyz, Vec3(0.0, 0.0, 0.28));
  EXPECT_EQ(u[1].inertia, (std::array<double, 6>{0.22689067591, 0.0, 0.0, 0.22689067591, 0.0, 0.0151074}));
  // Nothing merged into upper_arm_link: the merged values, rotated back from the engine's body
  // frame (z along the joint's y axis) to the link frame, are the file's.
  EXPECT_TRUE(u[1].merged.empty());
  EXPECT_EQ(u[1].merged_mass, 8.393);
  EXPECT_LT((u[1].merged_com - Vec3(0, 0, 0.28)).norm(), 1e-15);
  Mat3 I = Mat3::Zero();
  I.diagonal() << 0.22689067591, 0.22689067591, 0.0151074;
  EXPECT_LT((u[1].merged_inertia - I).cwiseAbs().maxCoeff(), 1e-15);
  // wrist_3_link carries the massless ee_link (off the path) and tool0 (the tip): listed, and
  // its mass properties unchanged.
  EXPECT_EQ(u[5].link, "wrist_3_link");
  ASSERT_EQ(u[5].merged.size(), 2u);
  EXPECT_EQ(u[5].merged[0], "ee_link (0 kg, fixed joint 'ee_fixed_joint')");
  EXPECT_EQ(u[5].merged[1], "tool0 (0 kg, fixed joint 'wrist_3_link-tool0_fixed_joint')");
  EXPECT_EQ(u[5].merged_mass, 0.1879);
  I.diagonal() << 0.0171364731454, 0.0171364731454, 0.033822;
  EXPECT_LT((u[5].merged_inertia - I).cwiseAbs().maxCoeff(), 1e-15);
  // A DH robot has none.
  EXPECT_TRUE(load_spec(source_path("specs/planar2.yaml")).robot.urdf_source.empty());
}

// The report shows the same numbers, in full, and says what was merged.
TEST(UrdfSource, ReportShowsTheFilesNumbers) {
  const std::string dir = temp_dir("ur5_report");
  const RunResult r = run_cli("report " + source_path("specs/ur5.yaml") + " --out " + dir + "/r --budget 200 --no-certify");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string md = read_file(dir + "/r/report.md");
  EXPECT_NE(md.find("| 2 | `shoulder_lift_joint` | [0.0, 0.13585, 0.0] | [0.0, 1.57079632679, 0.0] | [0.0, 1.0, 0.0] |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| `upper_arm_link` | 8.393 | [0.0, 0.0, 0.28] | [0.0, 0.0, 0.0] | "
                    "[0.22689067591, 0.0, 0.0, 0.22689067591, 0.0, 0.0151074] |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| `wrist_3_link` | ee_link (0 kg, fixed joint 'ee_fixed_joint'); tool0 (0 kg, fixed joint "
                    "'wrist_3_link-tool0_fixed_joint') | 0.1879 |"),
            std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(read_file(dir + "/r/report.json"));
  const nlohmann::json& u = j.at("robot").at("urdf");
  ASSERT_EQ(u.size(), 6u);
  EXPECT_EQ(u[0].at("inertial").at("inertia_kgm2")[0].get<double>(), 0.010267495893);
  EXPECT_EQ(u[5].at("merged").size(), 2u);
}

}  // namespace
}  // namespace cdcsynth::test
