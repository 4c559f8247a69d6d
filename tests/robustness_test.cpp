// Robustness of the library (issue 13): checked counts, the YAML loader's refusals, atomic
// outputs (a full device, a symlink, a FIFO, a size limit that cuts gnuplot short) and the
// signal cleanup of temporary files. The command-line cases are in robustness_cli_test.cpp.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <functional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/report/plot.hpp"
#include "cdcsynth/report/progress.hpp"
#include "cdcsynth/studies/validation.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

namespace fs = std::filesystem;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// planar2.yaml with `extra` appended (a later top-level key) or a line replaced.
std::string spec_with(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/spec.yaml";
  std::ofstream(path) << text;
  return path;
}

const std::string kPlanarText = R"(name: t
robot:
  gravity: [0, -9.81, 0]
  links:
    - {a: 0.5, mass: 1.0, com: [-0.25, 0, 0]}
    - {a: 0.5, mass: 1.0, com: [-0.25, 0, 0]}
trajectory: {q_init: [0, 0], q_final: [0.5, 0.5], duration: 2s}
)";

TEST(Robustness, CheckedCountRefusesWhatNoIntegerHolds) {
  EXPECT_EQ(checked_count(2.0 / 1e-3, limits::kMaxTicks, "f", "ticks", 'r'), 2000);
  EXPECT_EQ(checked_count(1e8, limits::kMaxTicks, "f", "ticks"), 100000000);  // the maximum itself
  EXPECT_EQ(checked_count(2.5, 10, "f", "x", 'c'), 3);
  for (double bad : std::initializer_list<double>{1e8 + 1, 1e300, -1.0, NAN, INFINITY, -INFINITY}) {
    const std::string m = message_of([&] { checked_count(bad, limits::kMaxTicks, "trajectory.duration", "ticks"); });
    EXPECT_NE(m.find("trajectory.duration: ticks would be"), std::string::npos) << bad << ": " << m;
    EXPECT_NE(m.find("100000000"), std::string::npos) << m;
  }
}

TEST(Robustness, CountsAreCheckedWhenTheSpecIsRead) {
  const std::string dir = test::temp_dir("robust_counts");
  struct Case { std::string append, field, max; };
  for (const Case& c : {Case{"sampling: {talpha: 1e-300}\n", "sampling.talpha", "100000000"},
                        Case{"analysis: {budget: 1e12}\n", "analysis.budget", "10000000"},
                        Case{"sampling: {substeps: 20000}\n", "sampling.substeps", "10000"},
                        Case{"ctm: {tgamma: 1e300s}\n", "ctm.tgamma", "100000000"}}) {
    const std::string m = message_of([&] { load_spec(spec_with(dir, kPlanarText + c.append)); });
    EXPECT_NE(m.find(dir + "/spec.yaml:"), std::string::npos) << m;
    EXPECT_NE(m.find(c.field), std::string::npos) << m;
    EXPECT_NE(m.find(c.max), std::string::npos) << m;
  }
  // duration 1e9 s: 1e12 ticks at 1 ms; the message names the duration's line.
  std::string text = kPlanarText;
  text.replace(text.find("duration: 2s"), 12, "duration: 1e9s");
  const std::string m = message_of([&] { load_spec(spec_with(dir, text)); });
  EXPECT_NE(m.find("spec.yaml:7: trajectory.duration: the number of simulation ticks"), std::string::npos) << m;
}

TEST(Robustness, YamlKeysAreScalarAndUnique) {
  const std::string dir = test::temp_dir("robust_yaml");
  // Two gains: maps; yaml-cpp would silently use the first.
  const std::string dup = message_of([&] {
    load_spec(spec_with(dir, kPlanarText + "gains: {ks: 10}\ngains: {ks: 20}\n"));
  });
  EXPECT_NE(dup.find("spec.yaml:9: gains: duplicate key"), std::string::npos) << dup;
  const std::string inner = message_of([&] { load_spec(spec_with(dir, kPlanarText + "gains: {ks: 10, ks: 20}\n")); });
  EXPECT_NE(inner.find("spec.yaml:8: gains.ks: duplicate key"), std::string::npos) << inner;
  const std::string key = message_of([&] { load_spec(spec_with(dir, kPlanarText + "gains: {[]: 1}\n")); });
  EXPECT_NE(key.find("spec.yaml:8: gains: a key must be a plain name"), std::string::npos) << key;
  const std::string top = message_of([&] { load_spec(spec_with(dir, "{[]: 1}\n")); });
  EXPECT_NE(top.find("spec.yaml:1: a key must be a plain name"), std::string::npos) << top;
}

TEST(Robustness, YamlNestingAndAliasBombsAreRefusedBeforeTheyCost) {
  const std::string dir = test::temp_dir("robust_yaml_bomb");
  const std::string deep = message_of([&] { load_spec(spec_with(dir, "a: " + std::string(100000, '[') + "\n")); });
  EXPECT_NE(deep.find("nested deeper than 64"), std::string::npos) << deep;
  std::string dashes;
  for (int i = 0; i < 2000; ++i) dashes += "- ";
  const std::string block = message_of([&] { load_spec(spec_with(dir, "a:\n" + dashes + "x\n")); });
  EXPECT_NE(block.find("deeper than 1000 columns"), std::string::npos) << block;
  // Nine levels of ten aliases each: 10^9 nodes if expanded.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int k = 1; k <= 9; ++k) {
    const std::string p = "*a" + std::to_string(k - 1);
    bomb += "a" + std::to_string(k) + ": &a" + std::to_string(k) + " [" + p;
    for (int j = 1; j < 10; ++j) bomb += ", " + p;
    bomb += "]\n";
  }
  const std::string alias = message_of([&] { load_spec(spec_with(dir, bomb)); });
  EXPECT_NE(alias.find("more than 1000000 YAML nodes"), std::string::npos) << alias;
}

TEST(Robustness, DegenerateSpecValuesAreRefused) {
  const std::string dir = test::temp_dir("robust_degenerate");
  struct Case { std::string text, message; };
  std::string g = kPlanarText;
  g.replace(g.find("[0, -9.81, 0]"), 13, "[0, -1e300, 0]");
  std::string slash = kPlanarText;
  slash.replace(0, 7, "name: ../../etc");
  for (const Case& c : {Case{kPlanarText + "payloads: []\n", "payloads: expected at least one payload"},
                        Case{kPlanarText + "controllers: []\n", "controllers: expected a non-empty list"},
                        Case{g, "robot.gravity: |gravity| must be at most 1000"},
                        Case{slash, "name: must not contain '/'"},
                        Case{"name: ..\n" + kPlanarText.substr(8), "name: must be 1..200 characters"}}) {
    const std::string m = message_of([&] { load_spec(spec_with(dir, c.text)); });
    EXPECT_NE(m.find(c.message), std::string::npos) << m;
  }
}

TEST(Robustness, WriteErrorsNameTheSystemsReason) {
  // /dev/full is a device: written through (never replaced), and every write fails.
  const std::string m = message_of([] { write_file_atomic("/dev/full", "x"); });
  EXPECT_NE(m.find("No space left on device"), std::string::npos) << m;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  const std::string dir = test::temp_dir("robust_write");
  const std::string missing = message_of([&] { write_file_atomic(dir + "/no/such/folder/x.json", "x"); });
  EXPECT_NE(missing.find("No such file or directory"), std::string::npos) << missing;
  EXPECT_THROW(check_output_file("--json", dir + "/no/x.json"), InputError);
  EXPECT_THROW(check_output_file("--json", dir), InputError);  // a folder
  std::ofstream(dir + "/file") << "kept";
  EXPECT_THROW(check_output_folder("--out", dir + "/file"), InputError);
  EXPECT_EQ(test::read_file(dir + "/file"), "kept");
  EXPECT_NO_THROW(check_output_folder("--out", dir + "/new/deeper"));
  EXPECT_FALSE(fs::exists(dir + "/new"));  // checking creates nothing
}

TEST(Robustness, SymlinksAndFifosAreWrittenThroughNeverReplaced) {
  const std::string dir = test::temp_dir("robust_links");
  fs::create_directories(dir + "/real");
  std::ofstream(dir + "/real/out.json") << "old";
  fs::create_symlink("real/out.json", dir + "/link.json");
  write_file_atomic(dir + "/link.json", "new");
  EXPECT_TRUE(fs::is_symlink(dir + "/link.json"));
  EXPECT_EQ(test::read_file(dir + "/real/out.json"), "new");
  fs::create_symlink("real/later.json", dir + "/dangling.json");  // its target is created
  write_file_atomic(dir + "/dangling.json", "made");
  EXPECT_TRUE(fs::is_symlink(dir + "/dangling.json"));
  EXPECT_EQ(test::read_file(dir + "/real/later.json"), "made");
  ASSERT_EQ(::mkfifo((dir + "/fifo").c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = test::read_file(dir + "/fifo"); });
  write_file_atomic(dir + "/fifo", "through the pipe");
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(dir + "/fifo"));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos);
}

// In a child: a file-size limit that cuts gnuplot's SVG short. Nothing may appear under the
// final name, no temporary may stay, and the message says the SVG was incomplete.
TEST(Robustness, ACutShortSvgIsNeverLeftUnderItsName) {
  const std::string dir = test::temp_dir("robust_svg");
  PlotFigure f;
  PlotPanel p;
  p.title = "t";
  PlotSeries s;
  for (int i = 0; i < 50; ++i) s.x.push_back(i), s.y.push_back(std::sin(i * 0.1));
  p.series.push_back(s);
  f.panels.push_back(p);
  render_svg(f, dir + "/whole.svg");  // without the limit it is drawn
  const std::string whole = test::read_file(dir + "/whole.svg");
  ASSERT_NE(whole.find("</svg>"), std::string::npos);
  // A limit between the script's size and the SVG's: the script is written, gnuplot is cut.
  const size_t script = gnuplot_script(f, dir + "/cut.svg").size();
  ASSERT_LT(script + 1000, whole.size()) << "the test needs an SVG larger than its script";
  const rlim_t limit = (script + whole.size()) / 2;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG instead
    const rlimit lim{limit, limit};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    std::string m = message_of([&] { render_svg(f, dir + "/cut.svg"); });
    std::ofstream(dir + "/message.txt") << m;
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const std::string m = test::read_file(dir + "/message.txt");
  EXPECT_NE(m.find("drawing " + dir + "/cut.svg failed"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(dir + "/cut.svg"));
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "whole.svg" || name == "message.txt") << "left behind: " << name;
  }
}

TEST(Robustness, SigtermRemovesLiveTemporariesAndExits143) {
  const std::string dir = test::temp_dir("robust_signal");
  const std::string tmp = dir + "/.report.json.tmp.1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    install_signal_cleanup();
    TempFile t(tmp);
    std::ofstream(t.path()) << "half";
    ::raise(SIGTERM);
    ::_exit(0);  // not reached
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_FALSE(fs::exists(tmp));
}

TEST(Robustness, LongWorkShowsProgressShortWorkIsSilent) {
  using namespace std::chrono_literals;
  std::ostringstream quiet;
  {
    TickProgress p(quiet, "simulate", 100, 10s);
    p.add(100);
  }
  EXPECT_EQ(quiet.str(), "");  // done before the first period: no line
  std::ostringstream loud;
  {
    TickProgress p(loud, "simulate", 1000, 20ms);
    p.add(250);
    std::this_thread::sleep_for(400ms);
    p.add(750);
  }
  EXPECT_NE(loud.str().find("simulate: 25 % (250 of 1000 ticks)"), std::string::npos) << loud.str();
  EXPECT_NE(loud.str().find("simulate: 100 % (1000 of 1000 ticks)"), std::string::npos) << loud.str();
  // The observer counts every tick of a run: K + 1 of them.
  const Spec spec = load_spec(test::source_path("specs/planar2.yaml"));
  std::ostringstream none;
  TickProgress p(none, "simulate", run_ticks(spec));
  {
    ProgressObserver o(p);
    const RunResult r = simulate(run_inputs(spec), SimulationCase{"theorem1", 0.0, 0.01, spec.true_plant.relative}, &o);
    EXPECT_EQ(r.metrics.samples, run_ticks(spec));
  }
  EXPECT_EQ(p.done(), run_ticks(spec));
}

// simulate --validate's progress: validate() reports every run once, from its workers, and
// the last report is "total of total" (the CLI prints it through a TickProgress of "runs").
TEST(Robustness, ValidationReportsEveryRunToItsProgress) {
  const Spec spec = load_spec(test::source_path("specs/planar2.yaml"));
  ValidationOptions o;
  o.controllers = {"theorem1"};
  o.tbetas = {0.01};
  o.samples = 3;
  o.use_analysis = false;
  o.threads = 2;
  std::atomic<long> calls{0}, last_total{0}, max_done{0};
  o.progress = [&](long done, long total) {
    ++calls;
    last_total = total;
    long m = max_done.load();
    while (done > m && !max_done.compare_exchange_weak(m, done)) {}
  };
  const ValidationReport r = validate(spec, o);
  const long runs = r.corners + r.random_points;  // one controller, one T_beta
  EXPECT_GT(runs, 3);
  EXPECT_EQ(calls.load(), runs);
  EXPECT_EQ(last_total.load(), runs);
  EXPECT_EQ(max_done.load(), runs);
  std::ostringstream out;
  {
    TickProgress p(out, "simulate --validate", runs, std::chrono::milliseconds(20), "runs");
    p.add(runs);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_NE(out.str().find("simulate --validate: 100 % (" + std::to_string(runs) + " of " + std::to_string(runs) + " runs)"),
            std::string::npos) << out.str();
}

// analyze and check report each bound as it ends, sampled then certified (issue 13 §6): a
// vacuous bound counts at once, so the count reaches the total; LazyProgress prints it.
TEST(Robustness, AnalysisReportsEveryBoundToItsProgress) {
  const Spec spec = load_spec(test::source_path("specs/planar2.yaml"));
  AnalysisOptions o;
  o.tbeta = {0.01, 0.02};
  o.variants = {LemmaVariant::Paper, LemmaVariant::Split};  // the paper variant: vacuous bounds
  o.budget = 200;
  o.certify = true;
  o.certify_options.max_boxes = 50;
  std::ostringstream out;
  LazyProgress printer(out, "analyze", "bounds", std::chrono::milliseconds(1));
  std::atomic<long> calls{0}, zero_calls{0}, last_total{0}, max_done{0};
  o.progress = [&](long done, long total) {
    (done == 0 ? zero_calls : calls)++;
    last_total = total;
    long m = max_done.load();
    while (done > m && !max_done.compare_exchange_weak(m, done)) {}
    printer(done, total);
  };
  run_analysis(run_inputs(spec), o);
  const long bounds = 2 * 2 * 4;  // T_beta x variants x (N, M, N_inf, M_inf)
  EXPECT_EQ(zero_calls.load(), 1);
  EXPECT_EQ(calls.load(), 2 * bounds);  // sampled, then certified
  EXPECT_EQ(last_total.load(), 2 * bounds);
  EXPECT_EQ(max_done.load(), 2 * bounds);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  printer.stop();
  EXPECT_NE(out.str().find("analyze: 100 % (32 of 32 bounds)"), std::string::npos) << out.str();
  o.certify = false;  // sampled only: each bound once
  calls = 0;
  o.progress = [&](long done, long total) { calls += done > 0; last_total = total; };
  run_analysis(run_inputs(spec), o);
  EXPECT_EQ(calls.load(), bounds);
  EXPECT_EQ(last_total.load(), bounds);
}

}  // namespace
}  // namespace cdcsynth
