#include "test_util.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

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

Spec point_mass_pendulum(double m, double l, double P) {
  Spec s;
  s.path = "pendulum";
  Body b;
  b.name = "link";
  b.mass = m;
  b.com = Vec3(l, 0, 0);
  s.robot.bodies.push_back(b);
  s.robot.tool.p = Vec3(l, 0, 0);
  s.robot.gravity = Vec3(0, -9.81, 0);
  s.uncertainty.payload_min = 0, s.uncertainty.payload_max = P;
  s.trajectory.type = "cycloidal";
  s.trajectory.q_init = s.trajectory.q_final = VecN::Constant(1, -3.14159265358979323846 / 2);
  s.trajectory.duration = 2.0;
  s.gains.kv = VecN::Constant(1, 20), s.gains.kp = VecN::Constant(1, 100);
  s.gains.ks = 100, s.gains.gamma = 0.1;
  return s;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  return nlohmann::json::parse(in);
}

std::string paper3dof_with_drive_train(const std::string& name, const std::string& drive_train,
                                       const std::string& uncertainty) {
  std::string text = read_file(source_path("specs/paper3dof.yaml"));
  const auto put_after = [&](const std::string& anchor, const std::string& what) {
    const size_t at = text.find(anchor);
    if (at == std::string::npos) throw std::runtime_error("specs/paper3dof.yaml has no '" + anchor + "'");
    text.insert(at + anchor.size(), what);
  };
  put_after("robot:\n", "  drive_train: {" + drive_train + "}\n");
  put_after("uncertainty:", "\n  " + uncertainty);
  const std::string file = temp_dir(name) + "/paper3dof-drive.yaml";
  std::ofstream(file) << text;
  return file;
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

std::string shared_fixture(const std::string& name, const std::function<void(const std::string&)>& build) {
  namespace fs = std::filesystem;
  // The binary's size and modification time tell one build from the next.
  struct stat self{};
  ::stat("/proc/self/exe", &self);
  const std::string key = std::to_string(self.st_size) + "_" + std::to_string(self.st_mtim.tv_sec) + "_" +
                          std::to_string(self.st_mtim.tv_nsec);
  const fs::path d = fs::temp_directory_path() / ("cdcsynth_fixture_" + name + "_" + key);
  const std::string lock_path = d.string() + ".lock";
  const int lock = ::open(lock_path.c_str(), O_CREAT | O_RDWR, 0644);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  const fs::path complete = d.string() + ".complete";
  if (!fs::exists(complete)) {
    fs::remove_all(d);
    fs::create_directories(d);
    build(d.string());
    std::ofstream(complete) << "built by process " << ::getpid() << "\n";
  }
  if (lock >= 0) ::close(lock);  // releases the lock
  return d.string();
}

}  // namespace cdcsynth::test
