#include "test_util.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cdcsynth::test {

RunResult run_cli(const std::string& args) {
  const std::string cmd = std::string(CDCSYNTH_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  RunResult r{-1, ""};
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t k;
  while ((k = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), k);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

std::string temp_dir(const std::string& name) {
  namespace fs = std::filesystem;
  // One folder per test process: ctest runs each test case in its own process, in
  // parallel, and two cases sharing a fixture name must not clear each other's files.
  const fs::path d = fs::temp_directory_path() /
                     ("cdcsynth_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

}  // namespace cdcsynth::test
