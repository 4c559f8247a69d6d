#pragma once
// Shared helpers for the tests: paths into the source tree and running the CLI.
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "cdcsynth/model/spec.hpp"

namespace cdcsynth::test {

/// n values drawn uniformly from [-scale, scale].
inline VecN random_vec(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VecN v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

inline std::string source_path(const std::string& rel) {
  return std::string(CDCSYNTH_SOURCE_DIR) + "/" + rel;
}

struct RunResult {
  int exit_code;
  std::string out;  // stdout and stderr together
};

/// Runs the built cdcsynth with `args` (shell-quoted by the caller).
RunResult run_cli(const std::string& args);

inline constexpr double kPi = 3.14159265358979323846;

/// The whole content of a file (binary), empty when it cannot be read.
std::string read_file(const std::string& path);
inline std::string read(const std::filesystem::path& p) { return read_file(p.string()); }

/// A JSON file parsed; throws (the test fails) when it cannot be read or parsed.
nlohmann::json read_json(const std::string& path);

/// A point mass m (kg) at distance l (m) on one joint with a horizontal axis, at rest hanging at
/// q = -pi/2 for 2 s, no parameter error, an unknown payload in [0, P] kg at the tip; K_v = 20,
/// K_p = 100, k_s = 100, gamma = 0.1. D = (m + p) l^2 in every configuration, D^ = m l^2.
Spec point_mass_pendulum(double m, double l, double P);

/// specs/paper3dof.yaml with `drive_train: {drive_train}` under robot: and `uncertainty` (YAML
/// lines such as "viscous: 0.2") added to its uncertainty set, written to a fresh folder
/// temp_dir(name); returns the file's path. Throws when the shipped file no longer has the
/// anchors it is edited at.
std::string paper3dof_with_drive_train(const std::string& name, const std::string& drive_train,
                                       const std::string& uncertainty);

/// A fresh empty directory under the build tree's temporary folder.
std::string temp_dir(const std::string& name);

/// A folder computed once per build of the test binary and shared by every test process
/// (ctest runs each test case in a process of its own): the first process to ask runs
/// `build(dir)` on an empty folder under an exclusive lock, the others wait for it and reuse
/// the result. Tests must only read it.
std::string shared_fixture(const std::string& name, const std::function<void(const std::string&)>& build);

}  // namespace cdcsynth::test
