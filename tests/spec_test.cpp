// Spec loading: good specs load with the right numbers; each kind of bad input exits 2
// with `FILE:LINE: field: what is wrong` and writes nothing.
#include "cdcsynth/model/spec.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <type_traits>
#include <utility>

#include "cdcsynth/io/errors.hpp"
#include "test_util.hpp"

using namespace cdcsynth;
using test::source_path;

namespace {

const char* kGood = R"(name: one
robot:
  gravity: [0, 0, -9.81]
  links:
    - name: l1
      a: 0.3
      alpha: 0
      mass: 1.5
      com: [-0.15, 0, 0]
      inertia: [0.001, 0.01, 0.01, 0, 0, 0]
uncertainty: {mass: 0.02, length: 0.01, payload: [0, 0.4]}
trajectory: {q_init: [0.1], q_final: [0.6], duration: 1s}
sampling: {talpha: 1ms, tbeta: [10ms, 20ms]}
)";

std::string write_spec(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/spec.yaml";
  std::ofstream(path) << text;
  return path;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

// Runs `dynamics` on a bad spec; expects exit 2, the message, and no JSON written.
void expect_rejected(const std::string& name, const std::string& text, const std::string& where) {
  const std::string dir = test::temp_dir("spec_" + name);
  const std::string path = write_spec(dir, text);
  const std::string json = dir + "/out.json";
  const auto r = test::run_cli("dynamics " + path + " --json " + json);
  EXPECT_EQ(r.exit_code, 2) << name << ": " << r.out;
  EXPECT_NE(r.out.find(path + ":" + where), std::string::npos)
      << name << ": expected '" << path << ":" << where << "' in: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(json)) << name << ": output written on error";
}

// run_inputs is the one place a Spec becomes what the lower layers read: it points at the
// spec's robot and uncertainty set (a study swaps those pointers, never copies the Spec),
// copies every setting, and refuses a temporary spec at compile time (it would dangle).
template <class T, class = void>
struct RunInputsAccepts : std::false_type {};
template <class T>
struct RunInputsAccepts<T, std::void_t<decltype(run_inputs(std::declval<T>()))>> : std::true_type {};
static_assert(RunInputsAccepts<const Spec&>::value, "run_inputs takes a spec that outlives it");
static_assert(!RunInputsAccepts<Spec&&>::value, "run_inputs must refuse a temporary spec");

TEST(Spec, RunInputsPointIntoTheSpecAndCopyEverySetting) {
  Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  spec.initial_q = VecN::Constant(spec.dof(), 0.1);   // none of the shipped specs sets these
  spec.initial_qd = VecN::Constant(spec.dof(), -0.2);
  spec.analysis.kappa = 3.0;
  const RunInputs r = run_inputs(spec);
  EXPECT_EQ(r.robot, &spec.robot);
  EXPECT_EQ(r.uncertainty, &spec.uncertainty);
  EXPECT_EQ(r.dof(), spec.dof());
  EXPECT_EQ(r.spec_path, spec.path);
  EXPECT_EQ(r.name, spec.name);
  EXPECT_EQ(r.true_plant.relative, spec.true_plant.relative);
  EXPECT_EQ(r.payloads, spec.payloads);
  EXPECT_EQ(r.controllers, spec.controllers);
  EXPECT_EQ(r.trajectory.type, spec.trajectory.type);
  EXPECT_EQ(r.trajectory.q_final, spec.trajectory.q_final);
  EXPECT_EQ(r.trajectory.duration, spec.trajectory.duration);
  EXPECT_EQ(r.ctm.kp, spec.ctm.kp);
  EXPECT_EQ(r.ctm.tgamma, spec.ctm.tgamma);
  EXPECT_EQ(r.gains.kv, spec.gains.kv);
  EXPECT_EQ(r.gains.ko, spec.gains.ko);
  EXPECT_EQ(r.gains.gamma, spec.gains.gamma);
  EXPECT_EQ(r.sampling.talpha, spec.sampling.talpha);
  EXPECT_EQ(r.sampling.tbeta, spec.sampling.tbeta);
  EXPECT_EQ(r.sampling.substeps, spec.sampling.substeps);
  EXPECT_EQ(r.analysis.seed, spec.analysis.seed);
  EXPECT_EQ(r.analysis.budget, spec.analysis.budget);
  EXPECT_EQ(r.analysis.rho, spec.analysis.rho);
  EXPECT_EQ(r.analysis.kappa, spec.analysis.kappa);
  ASSERT_TRUE(r.initial_q && r.initial_qd);
  EXPECT_EQ(*r.initial_q, *spec.initial_q);
  EXPECT_EQ(*r.initial_qd, *spec.initial_qd);
}

TEST(Spec, GoodSpecLoads) {
  const std::string dir = test::temp_dir("spec_good");
  const Spec s = load_spec(write_spec(dir, kGood));
  EXPECT_EQ(s.dof(), 1);
  EXPECT_DOUBLE_EQ(s.robot.bodies[0].mass, 1.5);
  // Standard DH: the centre of mass is given in the distal frame; in the body frame it
  // sits at a + com_x = 0.15 m from the axis.
  EXPECT_NEAR(s.robot.bodies[0].com.x(), 0.15, 1e-15);
  EXPECT_EQ(s.uncertainty.size(), 2);  // mass and length; inertia has no bound
  EXPECT_DOUBLE_EQ(s.uncertainty.payload_max, 0.4);
  ASSERT_EQ(s.sampling.tbeta.size(), 2u);
  EXPECT_DOUBLE_EQ(s.sampling.tbeta[1], 0.02);
  const auto r = test::run_cli("dynamics " + dir + "/spec.yaml --q 0.5");
  EXPECT_EQ(r.exit_code, 0) << r.out;
}

TEST(Spec, PaperSpecHasTheFiveUncertainParameters) {
  const Spec s = load_spec(source_path("specs/paper3dof.yaml"));
  ASSERT_EQ(s.uncertainty.size(), 5);
  std::vector<std::string> names;
  for (const auto& p : s.uncertainty.parameters) names.push_back(p.name());
  EXPECT_EQ(names, (std::vector<std::string>{"link1.inertia", "link2.mass", "link2.length",
                                             "link3.mass", "link3.length"}));
  for (double r : s.true_plant.relative) EXPECT_NEAR(r, 1.0 / 1.01 - 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.gains.ko, 10.0);
  EXPECT_DOUBLE_EQ(s.ctm.tgamma, 0.01);
}

TEST(Spec, MissingField) {
  expect_rejected("missing", replace(kGood, "      mass: 1.5\n", ""), "5: robot.links[0].mass: missing");
}
TEST(Spec, NegativeMass) {
  expect_rejected("negmass", replace(kGood, "mass: 1.5", "mass: -1.5"), "8: robot.links[0].mass: must be >= 0");
}
TEST(Spec, InertiaNotPositiveSemiDefinite) {
  expect_rejected("inertia", replace(kGood, "[0.001, 0.01, 0.01, 0, 0, 0]", "[0.001, 0.01, 0.01, 0.05, 0, 0]"),
                  "10: robot.links[0].inertia: the inertia tensor is not positive semi-definite");
}
TEST(Spec, WrongVectorLength) {
  expect_rejected("veclen", replace(kGood, "q_init: [0.1]", "q_init: [0.1, 0.2]"),
                  "12: trajectory.q_init: expected 1 numbers, got 2");
}
TEST(Spec, UnknownKey) {
  expect_rejected("unknown", replace(kGood, "      alpha: 0\n", "      alpha: 0\n      colour: red\n"),
                  "8: robot.links[0].colour: unknown key; allowed here:");
}
TEST(Spec, NonNumericValue) {
  expect_rejected("nonnum", replace(kGood, "a: 0.3", "a: zero.3"), "6: robot.links[0].a: 'zero.3' is not a number");
}
TEST(Spec, TbetaNotAMultipleOfTalpha) {
  expect_rejected("tbeta", replace(kGood, "tbeta: [10ms, 20ms]", "tbeta: [10ms, 2.5ms]"),
                  "13: sampling.tbeta: 2.5 ms is not a positive integer multiple of T_alpha = 1 ms");
}
TEST(Spec, MalformedUrdf) {
  const std::string dir = test::temp_dir("spec_badurdf");
  std::ofstream(dir + "/bad.urdf") << "<robot name=\"x\"><link name=\"a\"><inertial></link></robot>";
  const std::string text = "name: u\nrobot:\n  kinematics: urdf\n  urdf: bad.urdf\n";
  const std::string path = write_spec(dir, text);
  const auto r = test::run_cli("dynamics " + path + " --json " + dir + "/out.json");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(path + ":4: robot.urdf: " + dir + "/bad.urdf: is not a valid URDF"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.json"));
}
TEST(Spec, YamlSyntaxError) {
  expect_rejected("syntax", replace(kGood, "links:\n", "links: [\n"), "");
}

TEST(Spec, BadCommandLineValuesExitTwo) {
  const std::string spec = source_path("specs/paper3dof.yaml");
  EXPECT_EQ(test::run_cli("dynamics " + spec + " --q 1,2").exit_code, 2);
  EXPECT_EQ(test::run_cli("dynamics " + spec + " --q a,b,c").exit_code, 2);
  EXPECT_EQ(test::run_cli("dynamics " + spec + " --plant corner:++").exit_code, 2);
  EXPECT_EQ(test::run_cli("dynamics " + spec + " --payload -1").exit_code, 2);
  EXPECT_EQ(test::run_cli("dynamics " + spec + " --bogus").exit_code, 2);
  EXPECT_EQ(test::run_cli("dynamics /nonexistent.yaml").exit_code, 2);
}

}  // namespace

namespace {

std::string corner_error(const UncertaintySet& set, const std::string& signs) {
  try {
    corner(set, signs, 0.0);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

// Issue 12 §7: parameters by the robot's own body names, a corner by names, and a sign
// string of the wrong length that lists the order.
TEST(Spec, CornerByNamesAndTheOrderInTheMessage) {
  const Spec s = load_spec(source_path("specs/panda.yaml"));
  const UncertaintySet& u = s.uncertainty;
  int k3 = -1;
  for (int k = 0; k < u.size(); ++k)
    if (u.parameters[k].name() == "link3.mass") k3 = k;
  ASSERT_GE(k3, 0);
  EXPECT_EQ(u.parameters[k3].alias(), "panda_link3.mass");
  const PlantPoint by_alias = corner(u, "panda_link3.mass=+,joint2.armature=-", 0.0);
  const PlantPoint by_name = corner(u, "link3.mass=+,panda_link2.armature=-", 0.0);
  EXPECT_EQ(by_alias.relative, by_name.relative);
  int nonzero = 0;
  for (int k = 0; k < u.size(); ++k) {
    nonzero += by_alias.relative[k] != 0.0;
    if (k == k3) {
      EXPECT_EQ(by_alias.relative[k], u.parameters[k].bound);
    }
    if (u.parameters[k].name() == "joint2.armature") {
      EXPECT_EQ(by_alias.relative[k], -u.parameters[k].bound);
    }
  }
  EXPECT_EQ(nonzero, 2);  // the others stay nominal
  const std::string unknown = corner_error(u, "panda_link9.mass=+");
  EXPECT_NE(unknown.find("'panda_link9.mass' is not an uncertain parameter; the set has link1.mass (panda_link1.mass)"),
            std::string::npos) << unknown;
  EXPECT_NE(corner_error(u, "link3.mass=+,panda_link3.mass=-").find("given twice"), std::string::npos);
  EXPECT_NE(corner_error(u, "link3.mass=x").find("is not NAME=+ or NAME=-"), std::string::npos);
  const std::string length = corner_error(u, "+-");
  EXPECT_NE(length.find("expected " + std::to_string(u.size()) + " signs (one + or - per uncertain parameter, in this "
                        "order: link1.mass (panda_link1.mass), "), std::string::npos) << length;
}
