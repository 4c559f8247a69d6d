// Robustness through the command line (issue 13): each bad input gives exit 2 with the
// field and what is allowed before any work, and leaves the output folder as it was (no
// folder made, nothing half-written, a file named by --out untouched).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

namespace fs = std::filesystem;

const std::string kPlanarPath = source_path("specs/planar2.yaml");

std::string spec_copy(const std::string& dir, const std::string& extra, const std::string& from = "", const std::string& to = "") {
  std::string text = read_file(kPlanarPath);
  if (!from.empty()) text.replace(text.find(from), from.size(), to);
  const std::string path = dir + "/spec.yaml";
  std::ofstream(path) << text << extra;
  return path;
}

void expect_refused(const RunResult& r, const std::string& message) {
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(message), std::string::npos) << "expected '" << message << "' in:\n" << r.out;
  EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("LOWER bounds"), std::string::npos) << "refused only after the work:\n" << r.out;
}

TEST(RobustnessCli, CountsFromTheSpecAndOptionsHaveMaxima) {
  const std::string dir = temp_dir("robust_cli_counts");
  // Each crashed (segfault, abort, bad_alloc) before.
  const std::string long_run = spec_copy(dir, "", "duration: 2s", "duration: 1e9s");
  for (const char* cmd : {"analyze", "check", "simulate"})
    expect_refused(run_cli(std::string(cmd) + " " + long_run), "trajectory.duration: the number of simulation ticks");
  expect_refused(run_cli("analyze " + spec_copy(dir, "sampling: {talpha: 1e-300}\n")), "sampling.talpha");
  expect_refused(run_cli("analyze " + kPlanarPath + " --threads 100000"), "--threads: must be an integer in 1..256");
  expect_refused(run_cli("analyze " + kPlanarPath + " --budget 1000000000000"), "--budget: must be an integer in 100..10000000");
  expect_refused(run_cli("simulate " + kPlanarPath + " --validate --samples 1000000000"), "--samples: must be an integer in 0..1000000");
  expect_refused(run_cli("sweep " + kPlanarPath + " --tbeta 1ms:1e6s:1ms --out " + dir + "/s"), "above the maximum 100000");
  EXPECT_FALSE(fs::exists(dir + "/s"));
}

TEST(RobustnessCli, DegenerateOptionsAreRefused) {
  expect_refused(run_cli("analyze " + kPlanarPath + " --threads 0"), "--threads: must be an integer in 1..256");
  expect_refused(run_cli("report " + kPlanarPath + " --threads 0"), "--threads: must be an integer in 1..256");
  expect_refused(run_cli("analyze " + kPlanarPath + " --seed -1"), "--seed: must be an integer in 0..4294967295");
  expect_refused(run_cli("sweep " + kPlanarPath + " --seed -1"), "--seed: must be an integer in 0..4294967295");
  expect_refused(run_cli("analyze " + kPlanarPath + " --ko nan"), "--ko: must be a finite number");
  expect_refused(run_cli("analyze " + kPlanarPath + " --payload nan"), "--payload");
  expect_refused(run_cli("simulate " + kPlanarPath + " --payload nan"), "--payload");
  expect_refused(run_cli("sweep " + kPlanarPath + " --jobs 0"), "--jobs: must be an integer in 1..256");
}

TEST(RobustnessCli, YamlDuplicatesAndNonScalarKeysNameFileAndLine) {
  const std::string dir = temp_dir("robust_cli_yaml");
  const std::string dup = spec_copy(dir, "gains: {ks: 10}\ngains: {ks: 20}\n");
  expect_refused(run_cli("analyze " + dup), dir + "/spec.yaml:28: gains: duplicate key");
  expect_refused(run_cli("analyze " + spec_copy(dir, "gains: {[]: 1}\n")), dir + "/spec.yaml:27: gains: a key must be a plain name");
}

TEST(RobustnessCli, OutputPathsAreCheckedBeforeTheWork) {
  const std::string dir = temp_dir("robust_cli_out");
  std::ofstream(dir + "/file") << "mine";
  // --out naming a file: exit 2 (was exit 3 "filesystem error"), the file untouched.
  expect_refused(run_cli("report " + kPlanarPath + " --out " + dir + "/file"), "exists and is not a folder");
  expect_refused(run_cli("sweep " + kPlanarPath + " --out " + dir + "/file"), "exists and is not a folder");
  EXPECT_EQ(read_file(dir + "/file"), "mine");
  expect_refused(run_cli("analyze " + kPlanarPath + " --json " + dir + "/none/a.json"), "--json: cannot write");
  expect_refused(run_cli("simulate " + kPlanarPath + " --csv " + dir + "/none/a.csv"), "--csv: cannot write");
  expect_refused(run_cli("synth " + kPlanarPath + " --markdown " + dir), "--markdown: " + dir + " is a folder");
  // A sweep refused for a bad option creates no folder; the corrected run is then not
  // refused as "holds another sweep".
  expect_refused(run_cli("sweep " + kPlanarPath + " --tbeta 1500us --out " + dir + "/sweep"), "--tbeta");
  EXPECT_FALSE(fs::exists(dir + "/sweep"));
  expect_refused(run_cli("merge --out " + dir + "/file " + dir), "exists and is not a folder");
  // merge into a non-empty folder that is no sweep.
  fs::create_directories(dir + "/busy");
  std::ofstream(dir + "/busy/notes.txt") << "mine";
  fs::create_directories(dir + "/shard/");
  std::ofstream(dir + "/shard/manifest.json") << "{}";
  const RunResult m = run_cli("merge --out " + dir + "/busy " + dir + "/shard");
  EXPECT_EQ(m.exit_code, 2) << m.out;
  EXPECT_NE(m.out.find("manifest.json: sweep: missing"), std::string::npos) << m.out;
  EXPECT_EQ(fs::directory_iterator(dir + "/busy")->path().filename(), "notes.txt");
}

TEST(RobustnessCli, ASpecNameCannotLeadOutOfTheFolder) {
  const std::string dir = temp_dir("robust_cli_name");
  expect_refused(run_cli("report " + spec_copy(dir, "", "name: planar2", "name: ../../escaped")), "name: must not contain '/'");
  expect_refused(run_cli("sweep " + spec_copy(dir, "", "name: planar2", "name: ..")), "name: must be 1..200 characters");
}

// The exit status of `sh -c CMD` with stderr captured (stdout goes where CMD says).
RunResult run_shell(const std::string& cmd) {
  FILE* p = popen(("(" + cmd + ") 2>&1").c_str(), "r");
  RunResult r{-1, ""};
  if (!p) return r;
  std::array<char, 4096> buf;
  for (size_t k; (k = fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), k);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(RobustnessCli, AFailedWriteToStandardOutputIsAnError) {
  const std::string exe = CDCSYNTH_EXE;
  for (const std::string& args : {std::string("--version"), std::string("analyze --help")}) {
    const RunResult full = run_shell(exe + " " + args + " 2>&1 >/dev/full");
    EXPECT_EQ(full.exit_code, 2) << args << ": " << full.out;
    EXPECT_NE(full.out.find("writing standard output failed: No space left on device"), std::string::npos) << full.out;
    const RunResult closed = run_shell(exe + " " + args + " 2>&1 >&-");
    EXPECT_EQ(closed.exit_code, 2) << args << ": " << closed.out;
    EXPECT_NE(closed.out.find("writing standard output failed"), std::string::npos) << closed.out;
  }
  EXPECT_EQ(run_shell(exe + " --version >/dev/null").exit_code, 0);
}

// Found by fuzz_cli_args: boost's error message for an unknown option that holds one of
// its own placeholders looped forever.
TEST(RobustnessCli, AnOptionHoldingBoostsPlaceholderIsRefusedNotHung) {
  const RunResult r = run_shell("timeout 20 " + std::string(CDCSYNTH_EXE) + " analyze " + kPlanarPath +
                                " --sa%original_token%1. 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;  // 124: timeout killed it
  EXPECT_NE(r.out.find("cannot parse the argument '--sa%original_token%1.'"), std::string::npos) << r.out;
}

TEST(RobustnessCli, JsonThroughASymlinkOrDeviceKeepsIt) {
  const std::string dir = temp_dir("robust_cli_link");
  std::ofstream(dir + "/target.json") << "old";
  fs::create_symlink("target.json", dir + "/link.json");
  const RunResult r = run_cli("dynamics " + kPlanarPath + " --json " + dir + "/link.json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::is_symlink(dir + "/link.json"));
  EXPECT_NE(read_file(dir + "/target.json").find("\"D\""), std::string::npos);
  ASSERT_EQ(run_cli("dynamics " + kPlanarPath + " --json /dev/null").exit_code, 0);
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(RobustnessCli, ReportRefusesAnotherSpecsOrAnUnfinishedSweep) {
  const std::string dir = temp_dir("robust_cli_report_sweep");
  const std::string sweep = dir + "/sweep";
  // A shard with no point of its own: done at once, and it must not claim plots.
  const RunResult shard = run_cli("sweep " + kPlanarPath + " --tbeta 10ms,20ms --shard 3/3 --jobs 1 --budget 100 --out " + sweep);
  ASSERT_EQ(shard.exit_code, 0) << shard.out;
  EXPECT_EQ(shard.out.find("sweep_*.svg"), std::string::npos) << shard.out;
  EXPECT_NE(shard.out.find("no plots: this shard has no point"), std::string::npos) << shard.out;
  for (const auto& e : fs::directory_iterator(sweep)) EXPECT_NE(e.path().extension(), ".svg");
  expect_refused(run_cli("report " + source_path("specs/paper3dof.yaml") + " --out " + dir + "/r --sweep " + sweep),
                 "is a sweep of another spec (planar2");
  expect_refused(run_cli("report " + kPlanarPath + " --out " + dir + "/r --sweep " + sweep), "holds one shard of a sweep");
  EXPECT_FALSE(fs::exists(dir + "/r"));
}

TEST(RobustnessCli, SigtermDuringAReportExits143AndLeavesNoTemporary) {
  const std::string dir = temp_dir("robust_cli_sigterm");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(CDCSYNTH_EXE, CDCSYNTH_EXE, "report", kPlanarPath.c_str(), "--out", (dir + "/r").c_str(), "--budget", "200000",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::sleep(2);  // inside the analysis (a budget of 200000 takes minutes)
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  if (fs::exists(dir + "/r"))
    for (const auto& e : fs::directory_iterator(dir + "/r")) ADD_FAILURE() << "left behind: " << e.path();
}

}  // namespace
}  // namespace cdcsynth::test
