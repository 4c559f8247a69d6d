// cdcsynth export, software in the loop: the generated C compiled with the system compiler,
// loaded, and run on the simulation's plant. With double every Table II metric equals the
// built-in controller's to 1e-9 relative (paper3dof, puma560, the UR5 from its URDF); float
// is reported and stays within gamma where the built-in does; the CLI's refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "cdcsynth/codegen/export.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/report/export_text.hpp"
#include "cdcsynth/sim/exported.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

bool have_cc() { return std::system("command -v cc >/dev/null 2>&1") == 0; }

// The spec with its trajectory shortened to `seconds` (the export and both runs use it).
Spec shortened(const std::string& file, double seconds) {
  Spec spec = load_spec(source_path(file));
  spec.trajectory.duration = seconds;
  return spec;
}

struct Pair {
  RunMetrics builtin, exported;
};

Pair run_both(const Spec& spec, const std::string& controller, ExportScalar scalar, double payload,
              bool online = false) {
  ExportOptions o;
  o.controller = controller;
  o.scalar = scalar;
  o.online = online;
  const std::string dir = temp_dir("export_sil");
  write_export(generate_export(run_inputs(spec), o), dir, false);
  SimulationCase c;
  c.controller = controller;
  c.payload_kg = payload;
  c.tbeta_s = spec.sampling.tbeta.front();
  c.relative = spec.true_plant.relative;
  const RunMetrics a = simulate(run_inputs(spec), c).metrics;
  c.exported_dir = dir;
  return {a, simulate(run_inputs(spec), c).metrics};
}

void expect_equal_metrics(const Pair& p, const std::string& what) {
  EXPECT_EQ(p.builtin.samples, p.exported.samples) << what;
  EXPECT_LT(max_relative_difference(p.builtin, p.exported), 1e-9) << what;
  // Per metric, so that a failure says which.
  EXPECT_NEAR(p.exported.theta_max_deg, p.builtin.theta_max_deg, 1e-9 * p.builtin.theta_max_deg) << what;
  EXPECT_NEAR(p.exported.theta_rms_deg, p.builtin.theta_rms_deg, 1e-9 * p.builtin.theta_rms_deg) << what;
  EXPECT_NEAR(p.exported.tau_max_Nm, p.builtin.tau_max_Nm, 1e-9 * p.builtin.tau_max_Nm) << what;
  EXPECT_NEAR(p.exported.tau_rms_Nm, p.builtin.tau_rms_Nm, 1e-9 * p.builtin.tau_rms_Nm) << what;
}

TEST(ExportSil, DoubleEqualsTheBuiltInControllerOnPaper3dof) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  // 0.5 s crosses 50 latches at T_beta = 10 ms; the payload is one the model does not know.
  const Spec spec = shortened("specs/paper3dof.yaml", 0.5);
  for (const char* controller : {"theorem1", "theorem2"})
    expect_equal_metrics(run_both(spec, controller, ExportScalar::Double, 0.3), controller);
}

TEST(ExportSil, DoubleEqualsTheBuiltInControllerOnPuma560) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  const Spec spec = shortened("specs/puma560.yaml", 0.3);
  for (const char* controller : {"theorem1", "theorem2"})
    expect_equal_metrics(run_both(spec, controller, ExportScalar::Double, 1.0), controller);
}

TEST(ExportSil, DoubleEqualsTheBuiltInControllerOnTheUr5FromItsUrdf) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  const Spec spec = shortened("specs/ur5.yaml", 0.3);
  expect_equal_metrics(run_both(spec, "theorem2", ExportScalar::Double, 0.5), "ur5 theorem2");
}

// --feedforward online: the latch computes (30)-(31) with the generated dynamics; the runs
// are the built-in controller's to 1e-9 as with the table.
TEST(ExportSil, OnlineDoubleEqualsTheBuiltInController) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  const Spec paper = shortened("specs/paper3dof.yaml", 0.5), puma = shortened("specs/puma560.yaml", 0.3);
  for (const char* controller : {"theorem1", "theorem2"}) {
    expect_equal_metrics(run_both(paper, controller, ExportScalar::Double, 0.3, true), std::string("paper3dof ") + controller);
    expect_equal_metrics(run_both(puma, controller, ExportScalar::Double, 1.0, true), std::string("puma560 ") + controller);
  }
  const Spec ur5 = shortened("specs/ur5.yaml", 0.3);
  expect_equal_metrics(run_both(ur5, "theorem1", ExportScalar::Double, 0.5, true), "ur5 theorem1");
}

// The combined forms (46)-(47), (67)-(68): the generated RNEA at the measurement every tick.
TEST(ExportSil, OnlineCombinedFormsEqualTheBuiltInController) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  const Spec paper = shortened("specs/paper3dof.yaml", 0.5), puma = shortened("specs/puma560.yaml", 0.3);
  for (const char* controller : {"theorem1-combined", "theorem2-combined"}) {
    expect_equal_metrics(run_both(paper, controller, ExportScalar::Double, 0.3, true), std::string("paper3dof ") + controller);
    expect_equal_metrics(run_both(puma, controller, ExportScalar::Double, 1.0, true), std::string("puma560 ") + controller);
  }
}

TEST(ExportSil, TheWholeTrajectoryAndItsEndAreEqualToo) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  // 2 s and T_beta = 50 ms: the last row (at rest) latched at t = 2 s.
  Spec spec = load_spec(source_path("specs/paper3dof.yaml"));
  spec.sampling.tbeta = {0.05};
  expect_equal_metrics(run_both(spec, "theorem1", ExportScalar::Double, 0.5), "paper3dof 2 s");
}

// float and fixed are not double: the difference is reported (simulate prints it), and a
// loose 1 % on Table II's four metrics says the controller is still the same one (measured:
// about 1e-5 for float, 1e-3 for fixed, README.md). Where the built-in run keeps max ||s||
// (or ||s||_inf) within gamma, the exported one must too.
TEST(ExportSil, FloatAndFixedDifferLittleAndStayWithinGammaWhereTheBuiltInDoes) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  const Spec spec = shortened("specs/paper3dof.yaml", 0.5);
  for (ExportScalar scalar : {ExportScalar::Float, ExportScalar::Fixed})
    for (const char* controller : {"theorem1", "theorem2"}) {
      const std::string what = std::string(controller) + " " + scalar_name(scalar);
      const Pair p = run_both(spec, controller, scalar, 0.3);
      EXPECT_GT(max_relative_difference(p.builtin, p.exported), 1e-12) << what << ": not bit-equal to double";
      const auto rel = [](double a, double b) { return std::fabs(a - b) / std::fabs(a); };
      EXPECT_LT(rel(p.builtin.theta_max_deg, p.exported.theta_max_deg), 1e-2) << what;
      EXPECT_LT(rel(p.builtin.theta_rms_deg, p.exported.theta_rms_deg), 1e-2) << what;
      EXPECT_LT(rel(p.builtin.tau_max_Nm, p.exported.tau_max_Nm), 1e-2) << what;
      EXPECT_LT(rel(p.builtin.tau_rms_Nm, p.exported.tau_rms_Nm), 1e-2) << what;
      const bool inf = std::string(controller).rfind("theorem2", 0) == 0;
      const double gamma = spec.gains.gamma;
      if ((inf ? p.builtin.s_max_inf : p.builtin.s_max) <= gamma) {
        EXPECT_LE(inf ? p.exported.s_max_inf : p.exported.s_max, gamma) << what;
      }
    }
}

TEST(ExportSil, NoCompilerIsAClearInputError) {
  const Spec spec = shortened("specs/paper3dof.yaml", 0.1);
  const std::string dir = temp_dir("export_nocc");
  write_export(generate_export(run_inputs(spec), ExportOptions{}), dir, false);
  const char* old = std::getenv("CC");
  const std::string saved = old ? old : "";
  ::setenv("CC", "/nonexistent/cdcsynth-cc", 1);
  try {
    make_exported_controller(dir, spec.dof(), spec.sampling.talpha);
    ADD_FAILURE() << "no error without a compiler";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no C compiler: '/nonexistent/cdcsynth-cc' ($CC)"), std::string::npos)
        << e.what();
  }
  if (old) ::setenv("CC", saved.c_str(), 1); else ::unsetenv("CC");
}

TEST(ExportCli, RefusesUncertifiedGainsAndOtherFilesUnlessForced) {
  const std::string spec = source_path("specs/paper3dof.yaml");
  const std::string dir = temp_dir("export_cli");
  RunResult r = run_cli("export " + spec + " --out " + dir + "/a --no-certify");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("gains: theorem1 is not certified"), std::string::npos) << r.out;
  EXPECT_FALSE(std::ifstream(dir + "/a/README.md").good());
  r = run_cli("export " + spec + " --out " + dir + "/a --no-certify --force");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(read_file(dir + "/a/README.md").rfind("**NOT CERTIFIED", 0), 0u);
  // 2 s / 10 ms + 1 rows of 3 + 6 + 2 doubles.
  EXPECT_NE(r.out.find("feedforward table: 201 rows, 17688 bytes"), std::string::npos) << r.out;
  // Re-exporting into its own folder is fine; a folder with a foreign file is refused.
  std::ofstream(dir + "/b.txt") << "mine\n";
  r = run_cli("export " + spec + " --out " + dir + " --no-certify --force --scalar float");
  EXPECT_EQ(r.exit_code, 0) << r.out;  // --force also writes beside other files
  std::ofstream(dir + "/a/notes.txt") << "mine\n";
  r = run_cli("export " + spec + " --out " + dir + "/a --controller theorem2 --no-certify --force");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const std::string c = read_file(dir + "/a/cdc_controller.h");
  EXPECT_NE(c.find("\"theorem2\""), std::string::npos);
  r = run_cli("export " + spec + " --out " + dir + "/c --controller theorem1-combined --no-certify --force");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = run_cli("export " + spec + " --out " + dir + "/c --scalar half --no-certify --force");
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

// Gains that check certifies (those synth finds for the 1-DOF arm of synth_cli_test.cpp)
// export without --force; the README says by what, the header says CDC_CERTIFIED 1, and the
// loop reports max ||s|| against the certified gamma.
TEST(ExportCli, CertifiedGainsExportWithoutForce) {
  const std::string dir = temp_dir("export_cli_certified");
  const std::string spec = dir + "/arm1.yaml";
  std::ofstream(spec) << "name: arm1\nrobot:\n  kinematics: dh_standard\n  gravity: [0, -9.81, 0]\n  links:\n"
                         "    - {name: arm, a: 0.5, alpha: 0, d: 0, mass: 1, torque_limit: 50}\n"
                         "uncertainty: {mass: 0.2, payload: [0, 0]}\n"
                         "trajectory: {type: cycloidal, q_init: [0], q_final: [0], duration: 1s}\n"
                         "gains: {kv: 20, kp: 100, ks: 1.909, ko: 358.71, gamma: 0.0068739, delta: 0.3594}\n"
                         "sampling: {talpha: 1ms, tbeta: [10ms], substeps: 4}\nanalysis: {seed: 1, budget: 400}\n";
  const RunResult r = run_cli("export " + spec + " --out " + dir + "/ex");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("gains certified by check"), std::string::npos) << r.out;
  const std::string readme = read_file(dir + "/ex/README.md");
  EXPECT_EQ(readme.rfind("# cdc_controller: theorem1 for arm1", 0), 0u) << readme.substr(0, 120);
  EXPECT_NE(readme.find("Certified by `cdcsynth check`"), std::string::npos);
  EXPECT_NE(read_file(dir + "/ex/cdc_controller.h").find("#define CDC_CERTIFIED 1 "), std::string::npos);
  if (!have_cc()) return;
  const RunResult sim = run_cli("simulate " + spec + " --controller exported:" + dir + "/ex");
  EXPECT_EQ(sim.exit_code, 0) << sim.out;
  EXPECT_NE(sim.out.find("<= gamma = 0.0068739 rad/s (the bound check certified)"), std::string::npos) << sim.out;
}

TEST(ExportCli, ForeignFilesAreRefusedWithoutForce) {
  const std::string dir = temp_dir("export_cli_foreign");
  std::ofstream(dir + "/keep.txt") << "mine\n";
  // The folder check comes before the analysis and the certification, and writes nothing.
  const RunResult r = run_cli("export " + source_path("specs/paper3dof.yaml") + " --out " + dir + " --no-certify");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--out: " + dir + " holds other files than an export's (keep.txt)"), std::string::npos)
      << r.out;
  EXPECT_FALSE(std::ifstream(dir + "/README.md").good());
}

TEST(ExportCli, SimulateRunsTheExportBesideTheBuiltIn) {
  if (!have_cc()) GTEST_SKIP() << "no C compiler (cc) on PATH";
  const std::string dir = temp_dir("export_cli_sim");
  ASSERT_EQ(run_cli("export " + source_path("specs/planar2.yaml") + " --out " + dir + " --no-certify --force")
                .exit_code, 0);
  const RunResult r = run_cli("simulate " + source_path("specs/planar2.yaml") + " --controller exported:" + dir +
                              " --payload 0");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("exported C"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gamma"), std::string::npos) << r.out;
  // Its gains are built in: an override would compare two different controllers.
  const RunResult o = run_cli("simulate " + source_path("specs/planar2.yaml") + " --controller exported:" + dir +
                              " --ko 20");
  EXPECT_EQ(o.exit_code, 2) << o.out;
  EXPECT_NE(o.out.find("--ko: exported:DIR has its gains"), std::string::npos) << o.out;
}

}  // namespace
}  // namespace cdcsynth::test
