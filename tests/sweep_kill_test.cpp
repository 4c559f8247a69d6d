// A sweep killed with SIGKILL mid-run and resumed writes the same sweep.csv and sweep.json,
// byte for byte, as an uninterrupted sweep (issue 5). Runs the real command in a child
// process, kills it once at least one point is on disk and before the last one is.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;

using cdcsynth::test::read;

size_t lines_in(const fs::path& p) {
  std::ifstream in(p);
  size_t n = 0;
  std::string line;
  while (std::getline(in, line)) n += !line.empty();
  return n;
}

const std::vector<std::string> kArgs = {"sweep", cdcsynth::test::source_path("specs/paper3dof.yaml"),
                                        "--tbeta", "10ms:100ms:10ms", "--payload", "0",
                                        "--budget", "200", "--certify-budget", "100", "--no-plots"};

pid_t start_sweep(const std::string& out, const std::string& jobs, bool resume) {
  std::vector<std::string> args = kArgs;
  args.insert(args.end(), {"--jobs", jobs, "--out", out});
  if (resume) args.push_back("--resume");
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(CDCSYNTH_EXE)};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execv(CDCSYNTH_EXE, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SweepKill, SigkillThenResumeEqualsAnUninterruptedSweep) {
  const std::string whole = cdcsynth::test::temp_dir("sweep_kill_whole");
  const std::string killed = cdcsynth::test::temp_dir("sweep_kill_killed");
  ASSERT_EQ(wait_exit(start_sweep(whole, "1", false)), 0);

  for (const char* jobs : {"1", "2"}) {  // in-process points, then forked workers
    fs::remove_all(killed);
    const pid_t pid = start_sweep(killed, jobs, false);
    const fs::path points = fs::path(killed) / "points.jsonl";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (lines_in(points) < 1 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    kill(pid, SIGKILL);
    wait_exit(pid);
    const size_t done = lines_in(points);
    ASSERT_GE(done, 1u) << "no point finished before the kill";
    ASSERT_LT(done, 10u) << "the sweep finished before it could be killed: the test proves nothing";
    EXPECT_FALSE(fs::exists(fs::path(killed) / "sweep.csv") &&
                 read(fs::path(killed) / "sweep.csv") == read(fs::path(whole) / "sweep.csv"))
        << "a killed sweep must not look finished";
    ASSERT_EQ(wait_exit(start_sweep(killed, jobs, true)), 0) << "--jobs " << jobs;
    EXPECT_EQ(read(fs::path(killed) / "sweep.csv"), read(fs::path(whole) / "sweep.csv")) << "--jobs " << jobs;
    EXPECT_EQ(read(fs::path(killed) / "sweep.json"), read(fs::path(whole) / "sweep.json")) << "--jobs " << jobs;
  }
}

// An interrupted sweep leaves no worker file behind: the parent is stopped (SIGSTOP) while
// its workers run on, so that a finished worker's .point-N.json is on disk and not yet taken
// in; then SIGTERM and SIGCONT. The handler must remove it (and exit 128 + SIGTERM).
TEST(SweepKill, SigtermRemovesTheWorkersFiles) {
  const std::string dir = cdcsynth::test::temp_dir("sweep_term");
  fs::remove_all(dir);
  const pid_t pid = start_sweep(dir, "2", false);
  const fs::path points = fs::path(dir) / "points.jsonl";
  auto worker_files = [&] {
    size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      n += e.path().filename().string().rfind(".point-", 0) == 0;
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (lines_in(points) < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GE(lines_in(points), 1u) << "no point finished in 120 s";
  kill(pid, SIGSTOP);
  while (worker_files() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const size_t left = worker_files();
  kill(pid, SIGTERM);
  kill(pid, SIGCONT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_GE(left, 1u) << "no worker file appeared while the sweep was stopped: the test proves nothing";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_EQ(worker_files(), 0u) << "worker files left in " << dir;
}

}  // namespace
