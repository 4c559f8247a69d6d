// cdcsynth export, the generator: the table's size, refusals, warning-free C99 with gcc and
// clang, and the printed operation counts recounted by running the compiled code with a
// counting scalar type.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "cdcsynth/codegen/export.hpp"
#include "cdcsynth/io/errors.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

const Spec& paper3dof() {
  static const Spec s = load_spec(source_path("specs/paper3dof.yaml"));
  return s;
}

// The export of the spec file at `path` (generate_export reads a RunInputs, which points
// into a Spec that must outlive it).
GeneratedExport generate_from_file(const std::string& path, const ExportOptions& o) {
  const Spec spec = load_spec(path);
  return generate_export(run_inputs(spec), o);
}

void write_all(const GeneratedExport& g, const std::string& dir) {
  for (const auto& f : g.files) std::ofstream(dir + "/" + f.first) << f.second;
}

bool have(const std::string& prog) { return std::system(("command -v " + prog + " >/dev/null 2>&1").c_str()) == 0; }

TEST(ExportGenerate, TableHasOneRowPerTbetaSampleOfTheTrajectory) {
  const Spec spec = paper3dof();
  ExportOptions o;
  o.tbeta = 0.05;
  const GeneratedExport g = generate_export(run_inputs(spec), o);
  EXPECT_EQ(g.table_rows, 41);  // 2 s / 50 ms + 1
  EXPECT_EQ(g.ticks_per_latch, 50);
  // Per row: tau_ff (3), D^_d's upper triangle (6), cos and sin of the phase (2); 8 bytes each.
  EXPECT_EQ(g.table_bytes, 41 * 11 * 8);
  o.scalar = ExportScalar::Float;
  EXPECT_EQ(generate_export(run_inputs(spec), o).table_bytes, 41 * 11 * 4);
}

TEST(ExportGenerate, RefusesTheCombinedFormsCtmAndCsvTrajectories) {
  Spec spec = paper3dof();
  ExportOptions o;
  for (const char* name : {"theorem1-combined", "theorem2-combined", "ctm"}) {
    o.controller = name;
    EXPECT_THROW(generate_export(run_inputs(spec), o), InputError) << name;  // the table cannot hold the combined forms
  }
  o.online = true;
  o.controller = "theorem1-combined";
  EXPECT_NO_THROW(generate_export(run_inputs(spec), o));
  o.scalar = ExportScalar::Fixed;
  EXPECT_THROW(generate_export(run_inputs(spec), o), InputError);  // online needs sin and cos
  o.scalar = ExportScalar::Double;
  o.online = false;
  o.controller = "theorem1";
  spec.trajectory.type = "csv";
  EXPECT_THROW(generate_export(run_inputs(spec), o), InputError);
  spec.trajectory.type = "cycloidal";
  o.tbeta = 0.0105;  // not a multiple of T_alpha
  EXPECT_THROW(generate_export(run_inputs(spec), o), InputError);
}

TEST(ExportGenerate, NotCertifiedSaysSoInTheReadmesFirstLine) {
  ExportOptions o;
  o.certification = "test";
  const GeneratedExport g = generate_export(run_inputs(paper3dof()), o);
  const std::string readme = g.files.at(2).second;
  EXPECT_EQ(readme.rfind("**NOT CERTIFIED", 0), 0u) << readme.substr(0, 80);
  o.certified = true;
  EXPECT_NE(generate_export(run_inputs(paper3dof()), o).files.at(2).second.rfind("**NOT CERTIFIED", 0), 0u);
}

// -std=c99 -Wall -Wextra -pedantic -Werror, every controller and scalar, with gcc and clang.
TEST(ExportGenerate, CompilesWithoutWarningsWithGccAndClang) {
  std::vector<std::string> compilers;
  for (const char* c : {"gcc", "clang", "clang-14"})
    if (have(c)) compilers.push_back(c);
  if (compilers.size() < 2 || compilers[0] != "gcc") GTEST_SKIP() << "needs gcc and clang (clang-14)";
  if (compilers.size() == 3) compilers.pop_back();  // one clang is enough
  for (const char* file : {"specs/paper3dof.yaml", "specs/puma560.yaml"})
    for (const char* controller : {"theorem1", "theorem2"})
      for (ExportScalar scalar : {ExportScalar::Double, ExportScalar::Float, ExportScalar::Fixed}) {
        Spec spec = load_spec(source_path(file));
        ExportOptions o;
        o.controller = controller;
        o.scalar = scalar;
        for (bool online : {false, true}) {
          if (online && scalar == ExportScalar::Fixed) continue;  // refused: no sin, cos in Q format
          o.online = online;
          o.controller = online && scalar == ExportScalar::Float ? std::string(controller) + "-combined" : controller;
          const std::string dir = temp_dir("export_warnings");
          write_all(generate_export(run_inputs(spec), o), dir);
          for (const std::string& cc : compilers)
            for (const char* src : {"cdc_controller.c", "cdc_dynamics.c"}) {
              if (!online && std::string(src) == "cdc_dynamics.c") continue;
              const std::string cmd = cc + " -std=c99 -Wall -Wextra -pedantic -Werror -I" + dir + " -c " + dir + "/" +
                                      src + " -o " + dir + "/cdc.o 2>" + dir + "/log";
              EXPECT_EQ(std::system(cmd.c_str()), 0) << cc << " " << file << " " << controller << " "
                                                     << scalar_name(scalar) << (online ? " online " : " ") << src
                                                     << ":\n" << read_file(dir + "/log");
            }
        }
      }
}

// The float code as scripts/export_bench builds it, warning-free: ATmega328P and Cortex-M4.
TEST(ExportGenerate, FloatCompilesWithoutWarningsForAvrAndCortexM4) {
  const bool avr = have("avr-gcc");
  const bool arm = have("arm-none-eabi-gcc") &&  // with newlib's <math.h>
                   std::system("echo '#include <math.h>' | arm-none-eabi-gcc -E -x c - >/dev/null 2>&1") == 0;
  if (!avr && !arm)
    GTEST_SKIP() << "needs avr-gcc or arm-none-eabi-gcc with newlib: scripts/deps --export installs them";
  for (const char* file : {"specs/paper3dof.yaml", "specs/puma560.yaml"})
    for (const char* controller : {"theorem1", "theorem2"})
    for (ExportScalar scalar : {ExportScalar::Float, ExportScalar::Fixed}) {
      ExportOptions o;
      o.controller = controller;
      o.scalar = scalar;
      const std::string dir = temp_dir("export_cross");
      write_all(generate_from_file(source_path(file), o), dir);
      const std::string flags = " -Os -std=c99 -Wall -Wextra -pedantic -Werror -c " + dir + "/cdc_controller.c -o " +
                                dir + "/cdc.o 2>" + dir + "/log";
      if (avr) {
        EXPECT_EQ(std::system(("avr-gcc -mmcu=atmega328p" + flags).c_str()), 0)
            << file << " " << controller << " " << scalar_name(scalar) << ":\n" << read_file(dir + "/log");
      }
      if (arm) {
        EXPECT_EQ(std::system(("arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16" + flags)
                                  .c_str()),
                  0)
            << file << " " << controller << " " << scalar_name(scalar) << ":\n" << read_file(dir + "/log");
      }
    }
}

// scripts/export_bench's cycle counter on a firmware: it reads avr-libc's 4000-cycle
// calibration loop as 4000 + its set-up, and a cdc_step costs cycles.
TEST(ExportGenerate, SimavrCountsTheCalibrationLoopAndTheStep) {
  if (!have("avr-gcc") || std::system("test -f /usr/include/simavr/sim_avr.h") != 0)
    GTEST_SKIP() << "needs avr-gcc and libsimavr-dev: scripts/deps --export installs them";
  ExportOptions o;
  o.controller = "theorem2";
  o.scalar = ExportScalar::Float;
  const std::string dir = temp_dir("export_simavr");
  write_all(generate_from_file(source_path("specs/paper3dof.yaml"), o), dir);
  const std::string bench = source_path("bench/export");
  const std::string cmd = "gcc -std=c99 -O2 -I/usr/include/simavr " + bench + "/simavr_cycles.c -o " + dir +
                          "/cycles -lsimavr 2>" + dir + "/log && avr-gcc -mmcu=atmega328p -Os -std=c99 -I" + dir +
                          " " + bench + "/avr_main.c " + dir + "/cdc_controller.c -lm -o " + dir + "/fw.elf 2>>" +
                          dir + "/log && " + dir + "/cycles " + dir + "/fw.elf 10 2>>" + dir + "/log | tail -1 >" +
                          dir + "/out";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir + "/log");
  std::istringstream in(read_file(dir + "/out"));
  long step_max = 0, step_mean = 0, latch_tick = 0, latch = 0, calibration = 0;
  ASSERT_TRUE(in >> step_max >> step_mean >> latch_tick >> latch >> calibration) << read_file(dir + "/out");
  EXPECT_GE(calibration, 4000);
  EXPECT_LE(calibration, 4010);
  EXPECT_GT(step_mean, 0);
  EXPECT_LE(step_mean, step_max);
  EXPECT_GT(latch_tick, step_mean);  // a tick that latches also copies the row
  EXPECT_GT(latch, 0);
}

// The C code compiled as C++ with cdc_real a type that counts its operations: one tick that
// does not latch, one latch. The counts must equal those the generator printed.
const char* kCounter = R"(#include <cmath>
#include <cstdio>
struct Counted {
  double v;
  static long mul, add, div, sqrt;
  Counted(double x = 0) : v(x) {}
};
long Counted::mul = 0, Counted::add = 0, Counted::div = 0, Counted::sqrt = 0;
Counted operator*(Counted a, Counted b) { ++Counted::mul; return a.v * b.v; }
Counted operator+(Counted a, Counted b) { ++Counted::add; return a.v + b.v; }
Counted operator-(Counted a, Counted b) { ++Counted::add; return a.v - b.v; }
Counted operator/(Counted a, Counted b) { ++Counted::div; return a.v / b.v; }
Counted operator-(Counted a) { return -a.v; }
bool operator<(Counted a, Counted b) { return a.v < b.v; }
bool operator>(Counted a, Counted b) { return a.v > b.v; }
bool operator>=(Counted a, Counted b) { return a.v >= b.v; }
Counted sqrt(Counted a) { ++Counted::sqrt; return std::sqrt(a.v); }
Counted sqrtf(Counted a) { ++Counted::sqrt; return std::sqrt(a.v); }
long sin_cos = 0;
Counted sin(Counted a) { ++sin_cos; return std::sin(a.v); }
Counted cos(Counted a) { ++sin_cos; return std::cos(a.v); }
#define CDC_REAL_TYPE Counted
#include "cdc_controller.c"
#ifdef CDC_ONLINE
#include "cdc_dynamics.c"
#endif
static void print(const char* what) {
  std::printf("%s %ld %ld %ld %ld\n", what, Counted::mul, Counted::add, Counted::div, Counted::sqrt);
  Counted::mul = Counted::add = Counted::div = Counted::sqrt = 0;
}
int main() {
  cdc_state st;
  Counted q[CDC_N], qd[CDC_N], tau[CDC_N];
  for (int i = 0; i < CDC_N; ++i) { q[i] = 0.1 * i; qd[i] = 0.01; }
  cdc_init(&st);
  cdc_step(&st, q, qd, tau);  /* tick 0: latches row 0 */
  print("tick0");
  cdc_step(&st, q, qd, tau);  /* tick 1: no latch, the integral (74) runs */
  print("step");
  cdc_latch(&st, 1);
  print("latch");
  return 0;
}
)";

struct Counts {
  long mul = -1, add = -1, div = -1, sqrt = -1;
};

std::map<std::string, Counts> run_counter(const std::string& dir, bool online = false) {
  std::ofstream(dir + "/counter.cpp") << kCounter;
  const std::string exe = dir + "/counter";
  const std::string cmd = std::string("c++ -std=c++17 ") + (online ? "-DCDC_ONLINE " : "") + "-I" + dir + " " + dir +
                          "/counter.cpp -o " + exe + " 2>" + dir +
                          "/log && " + exe + " >" + dir + "/counts";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << read_file(dir + "/log");
  std::istringstream in(read_file(dir + "/counts"));
  std::map<std::string, Counts> out;
  std::string what;
  Counts c;
  while (in >> what >> c.mul >> c.add >> c.div >> c.sqrt) out[what] = c;
  return out;
}

TEST(ExportGenerate, PrintedOpCountsEqualThoseOfTheRunningCode) {
  if (!have("c++")) GTEST_SKIP() << "needs a C++ compiler (c++) to recount";
  for (const char* file : {"specs/paper3dof.yaml", "specs/puma560.yaml"})
    for (const char* controller : {"theorem1", "theorem2"}) {
      ExportOptions o;
      o.controller = controller;
      const GeneratedExport g = generate_from_file(source_path(file), o);
      const std::string dir = temp_dir("export_counts");
      write_all(g, dir);
      const auto counted = run_counter(dir);
      OpCount step = g.costs.feedback_total();
      step += g.costs.desired;
      const Counts s = counted.at("step"), l = counted.at("latch");
      EXPECT_EQ(s.mul, step.mul) << file << " " << controller;
      EXPECT_EQ(s.add, step.add) << file << " " << controller;
      EXPECT_EQ(s.div, step.div) << file << " " << controller;
      EXPECT_EQ(s.sqrt, step.sqrt) << file << " " << controller;
      EXPECT_EQ(l.mul + l.add + l.div + l.sqrt, g.costs.latch.mul + g.costs.latch.add);
      // The printed README carries the same totals.
      std::ostringstream total;
      total << "| **cdc_step, total** | " << step.mul << " | " << step.add << " | " << step.div << " | "
            << step.sqrt << " |";
      EXPECT_NE(g.files.at(2).second.find(total.str()), std::string::npos) << total.str();
    }
}

// --feedforward online: the latch (q_d(t_j), the generated RNEA and CRBA) recounted too.
TEST(ExportGenerate, OnlineLatchOpCountsEqualThoseOfTheRunningCode) {
  if (!have("c++")) GTEST_SKIP() << "needs a C++ compiler (c++) to recount";
  for (const char* file : {"specs/paper3dof.yaml", "specs/puma560.yaml"})
    for (const char* controller : {"theorem1", "theorem2"}) {
      ExportOptions o;
      o.controller = controller;
      o.online = true;
      const GeneratedExport g = generate_from_file(source_path(file), o);
      const std::string dir = temp_dir("export_online_counts");
      write_all(g, dir);
      const auto counted = run_counter(dir, true);
      const Counts l = counted.at("latch");
      EXPECT_EQ(l.mul, g.costs.latch.mul) << file << " " << controller;
      EXPECT_EQ(l.add, g.costs.latch.add) << file << " " << controller;
      EXPECT_EQ(l.div, g.costs.latch.div) << file << " " << controller;
      EXPECT_EQ(l.sqrt, g.costs.latch.sqrt) << file << " " << controller;
      // The paper's RNEA: 132n multiplications, 111n - 4 additions; this robot's, folded, fewer.
      const int n = load_spec(source_path(file)).dof();
      EXPECT_LT(g.costs.rnea.mul, 132 * n);
      EXPECT_LT(g.costs.rnea.add, 111 * n - 4);
    }
}

// Fixed point: the saturating helpers count through the generated code's CDC_COUNT hook.
const char* kFixedCounter = R"(#include <stdio.h>
static long cdc_count_mul, cdc_count_add, cdc_count_div, cdc_count_sqrt;
#define CDC_COUNT(op) (++cdc_count_##op)
#include "cdc_controller.c"
static void print(const char *what) {
  printf("%s %ld %ld %ld %ld\n", what, cdc_count_mul, cdc_count_add, cdc_count_div, cdc_count_sqrt);
  cdc_count_mul = cdc_count_add = cdc_count_div = cdc_count_sqrt = 0;
}
int main(void) {
  cdc_state st;
  cdc_real q[CDC_N], qd[CDC_N], tau[CDC_N];
  int i;
  for (i = 0; i < CDC_N; ++i) { q[i] = (cdc_real)(i << (CDC_FRAC - 3)); qd[i] = 1 << (CDC_FRAC - 7); }
  cdc_init(&st);
  cdc_step(&st, q, qd, tau);
  print("tick0");
  cdc_step(&st, q, qd, tau);
  print("step");
  cdc_latch(&st, 1);
  print("latch");
  return 0;
}
)";

TEST(ExportGenerate, FixedPointOpCountsEqualThoseOfTheRunningCode) {
  if (!have("cc")) GTEST_SKIP() << "needs a C compiler (cc) to recount";
  for (const char* file : {"specs/paper3dof.yaml", "specs/puma560.yaml"})
    for (const char* controller : {"theorem1", "theorem2"}) {
      ExportOptions o;
      o.controller = controller;
      o.scalar = ExportScalar::Fixed;
      const GeneratedExport g = generate_from_file(source_path(file), o);
      const std::string dir = temp_dir("export_fixed_counts");
      write_all(g, dir);
      std::ofstream(dir + "/counter.c") << kFixedCounter;
      const std::string cmd = "cc -std=c99 -I" + dir + " " + dir + "/counter.c -o " + dir + "/counter 2>" + dir +
                              "/log && " + dir + "/counter >" + dir + "/counts";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir + "/log");
      std::istringstream in(read_file(dir + "/counts"));
      std::map<std::string, Counts> counted;
      std::string what;
      Counts c;
      while (in >> what >> c.mul >> c.add >> c.div >> c.sqrt) counted[what] = c;
      OpCount step = g.costs.feedback_total();
      step += g.costs.desired;
      const Counts s = counted.at("step");
      EXPECT_EQ(s.mul, step.mul) << file << " " << controller;
      EXPECT_EQ(s.add, step.add) << file << " " << controller;
      EXPECT_EQ(s.div, step.div) << file << " " << controller;
      EXPECT_EQ(s.sqrt, step.sqrt) << file << " " << controller;
      const Counts l = counted.at("latch");
      EXPECT_EQ(l.mul + l.add + l.div + l.sqrt, 0);
    }
}

}  // namespace
}  // namespace cdcsynth::test
