// cdcsynth export, the generated dynamics (--feedforward online's C): cdc_rnea and
// cdc_mass_matrix compiled with the system compiler (warning-free under -std=c99 -Wall
// -Wextra -pedantic -Werror) and run at random states, against cdcsynth's own rnea and
// mass_matrix; constant folding makes them cheaper than the paper's 132n / 111n - 4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "cdcsynth/codegen/export.hpp"
#include "cdcsynth/dynamics/algorithms.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

std::string array(const VecN& v) {
  std::ostringstream o;
  o.precision(17);
  o << "{";
  for (int i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  return o.str() + "}";
}

TEST(ExportDynamics, GeneratedRneaAndMassMatrixEqualCdcsynthsDynamics) {
  if (std::system("command -v cc >/dev/null 2>&1") != 0) GTEST_SKIP() << "no C compiler (cc) on PATH";
  std::mt19937 rng(14);
  for (const char* file : {"specs/paper3dof.yaml", "specs/puma560.yaml", "specs/ur5.yaml", "specs/panda.yaml"}) {
    const Spec spec = load_spec(source_path(file));
    const int n = spec.dof();
    const GeneratedDynamics g = generate_dynamics(spec.robot, ExportScalar::Double);
    const std::string dir = temp_dir("export_dynamics");
    std::ofstream(dir + "/cdc_controller.h") << "typedef double cdc_real;\n#define CDC_N " << n << "\n";
    std::ofstream(dir + "/cdc_dynamics.c") << g.c_text;
    const Model model = build_model(spec.robot);
    Data data(n);
    std::ostringstream main;
    main << "#include <stdio.h>\n#include \"cdc_controller.h\"\n"
         << "void cdc_rnea(const cdc_real q[CDC_N], const cdc_real qd[CDC_N], const cdc_real qdd[CDC_N], cdc_real tau[CDC_N]);\n"
         << "void cdc_mass_matrix(const cdc_real q[CDC_N], cdc_real D[CDC_N][CDC_N]);\nint main(void) {\n"
         << "  cdc_real tau[CDC_N], D[CDC_N][CDC_N];\n  int i, j;\n";
    std::vector<std::vector<double>> expected;  // tau, then D row by row (more than a VecN holds)
    for (int p = 0; p < 5; ++p) {
      const VecN q = random_vec(rng, n, 3.0), qd = random_vec(rng, n, 2.0), qdd = random_vec(rng, n, 5.0);
      main << "  {\n    const cdc_real q[] = " << array(q) << ", qd[] = " << array(qd) << ", qdd[] = " << array(qdd)
           << ";\n    cdc_rnea(q, qd, qdd, tau);\n    cdc_mass_matrix(q, D);\n"
           << "    for (i = 0; i < CDC_N; ++i) printf(\"%.17g\\n\", tau[i]);\n"
           << "    for (i = 0; i < CDC_N; ++i) for (j = 0; j < CDC_N; ++j) printf(\"%.17g\\n\", D[i][j]);\n  }\n";
      const VecN tau = rnea(model, data, q, qd, qdd);
      const MatN D = mass_matrix(model, data, q);
      std::vector<double> all(tau.data(), tau.data() + n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) all.push_back(D(i, j));
      expected.push_back(all);
    }
    main << "  return 0;\n}\n";
    std::ofstream(dir + "/main.c") << main.str();
    const std::string cmd = "cc -std=c99 -O2 -Wall -Wextra -pedantic -Werror -I" + dir + " " + dir + "/main.c " + dir +
                            "/cdc_dynamics.c -lm -o " + dir + "/dyn 2>" + dir + "/log && " + dir + "/dyn >" + dir +
                            "/out";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << file << ":\n" << read_file(dir + "/log");
    std::istringstream in(read_file(dir + "/out"));
    for (const std::vector<double>& e : expected) {
      double scale = 1;
      for (double x : e) scale = std::max(scale, std::fabs(x));
      for (size_t i = 0; i < e.size(); ++i) {
        double got = 0;
        ASSERT_TRUE(in >> got) << file;
        EXPECT_NEAR(got, e[i], 1e-12 * scale) << file << " value " << i;
      }
    }
    // Folding the robot's constants beats the paper's general count (132n, 111n - 4).
    EXPECT_LT(g.rnea.mul, 132 * n) << file;
    EXPECT_LT(g.rnea.add, 111 * n - 4) << file;
    EXPECT_LE(g.rnea_sin_cos, 2 * n) << file;  // at most one sin and one cos a joint (joint 1 about gravity: none)
  }
}

}  // namespace
}  // namespace cdcsynth::test
