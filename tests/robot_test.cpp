// The uncertainty set and the perturbed plant: what each parameter error means, on the
// paper's arm where the effect has a closed form.
#include "cdcsynth/model/robot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

using namespace cdcsynth;

namespace {

using cdcsynth::test::kPi;
constexpr double m = 0.782, l = 0.23, g0 = 9.81;

Spec paper() { return load_spec(test::source_path("specs/paper3dof.yaml")); }

// Gravity torques of joints 2 and 3 with the arm horizontal (q2 = -pi/2, q3 = 0).
VecN horizontal_gravity(const RobotDescription& r) {
  const Model model = build_model(r);
  Data data(3);
  VecN q = VecN::Zero(3);
  q[1] = -kPi / 2;
  return gravity_torque(model, data, q).cwiseAbs();
}

TEST(Robot, PayloadIsAddedToTheLastLinkAtTheToolFrame) {
  const Spec s = paper();
  const RobotDescription r = perturbed(s.robot, s.uncertainty, PlantPoint{{}, 0.5});
  EXPECT_DOUBLE_EQ(r.bodies[2].mass, m + 0.5);  // added, not overwritten
  const VecN g = horizontal_gravity(r);
  EXPECT_NEAR(g[1], (m * l + (m + 0.5) * 2 * l) * g0, 1e-12);
  EXPECT_NEAR(g[2], (m + 0.5) * l * g0, 1e-12);
}

TEST(Robot, LengthErrorMovesThePointMassWithTheLinkEnd) {
  const Spec s = paper();
  // Parameters: link1.inertia, link2.mass, link2.length, link3.mass, link3.length.
  PlantPoint p{{0, 0, 0.01, 0, -0.01}, 0.0};
  const RobotDescription r = perturbed(s.robot, s.uncertainty, p);
  const double l2 = l * 1.01, l3 = l * 0.99;
  const VecN g = horizontal_gravity(r);
  EXPECT_NEAR(g[1], (m * l2 + m * (l2 + l3)) * g0, 1e-12);
  EXPECT_NEAR(g[2], m * l3 * g0, 1e-12);
}

TEST(Robot, MassAndInertiaErrorsScaleAsGiven) {
  const Spec s = paper();
  PlantPoint p{{0.01, -0.01, 0, 0.005, 0}, 0.0};
  const RobotDescription r = perturbed(s.robot, s.uncertainty, p);
  const Model model = build_model(r);
  Data data(3);
  EXPECT_NEAR(mass_matrix(model, data, VecN(VecN::Zero(3)))(0, 0), 0.0213 * 1.01, 1e-15);
  const VecN g = horizontal_gravity(r);
  EXPECT_NEAR(g[1], (m * 0.99 * l + m * 1.005 * 2 * l) * g0, 1e-12);
}

TEST(Robot, TruePlantOfThePaperDividesEveryParameterBy101) {
  const Spec s = paper();
  const RobotDescription r = perturbed(s.robot, s.uncertainty, s.true_plant);
  EXPECT_NEAR(r.bodies[1].mass, m / 1.01, 1e-12);
  EXPECT_NEAR(r.bodies[2].mass, m / 1.01, 1e-12);
  EXPECT_NEAR(r.bodies[0].inertia(2, 2), 0.0213 / 1.01, 1e-15);  // body z = the waist axis
  EXPECT_NEAR(r.tool.p.norm(), l / 1.01, 1e-15);
}

TEST(Robot, OutOfBoundErrorsAndBadCornersAreRejected) {
  const Spec s = paper();
  EXPECT_THROW(perturbed(s.robot, s.uncertainty, PlantPoint{{0.02, 0, 0, 0, 0}, 0}), InputError);
  EXPECT_THROW(perturbed(s.robot, s.uncertainty, PlantPoint{{0, 0}, 0}), InputError);
  EXPECT_THROW(perturbed(s.robot, s.uncertainty, PlantPoint{{}, -0.1}), InputError);
  EXPECT_THROW(corner(s.uncertainty, "++", 0), InputError);
  EXPECT_THROW(corner(s.uncertainty, "++x++", 0), InputError);
  const PlantPoint c = corner(s.uncertainty, "+-+-+", 0.3);
  EXPECT_EQ(c.relative, (std::vector<double>{0.01, -0.01, 0.01, -0.01, 0.01}));
  EXPECT_DOUBLE_EQ(c.payload, 0.3);
}

TEST(Robot, PointMassKeepsInertiaAboutTheNewCentre) {
  Body b;
  b.mass = 2.0;
  b.com = Vec3(0.1, 0, 0);
  b.inertia = Mat3::Identity() * 0.01;
  add_point_mass(b, 1.0, Vec3(0.4, 0, 0));
  EXPECT_NEAR(b.com.x(), 0.2, 1e-15);
  // About the new centre: 0.01 + 2*0.1^2 + 1*0.2^2 about the y and z axes.
  EXPECT_NEAR(b.inertia(1, 1), 0.01 + 2 * 0.01 + 1 * 0.04, 1e-15);
  EXPECT_NEAR(b.inertia(0, 0), 0.01, 1e-15);
}

TEST(Robot, DynamicsCommandWritesJson) {
  const std::string dir = test::temp_dir("dyn_json");
  const auto r = test::run_cli("dynamics " + test::source_path("specs/paper3dof.yaml") +
                               " --q 0.4,-0.1,0.2 --qd 0.1,0.2,0.3 --payload 0.3 --plant corner:+++++ --json " +
                               dir + "/d.json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("D(q) [kg m^2]"), std::string::npos);
  std::ifstream in(dir + "/d.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"D\"", "\"h\"", "\"gravity\"", "\"tau\""})
    EXPECT_NE(text.find(key), std::string::npos) << key;
}

}  // namespace
