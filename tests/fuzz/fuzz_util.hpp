#pragma once
// Helpers shared by the libFuzzer targets: a private scratch folder per process (libFuzzer
// runs one input at a time in a process, so one folder per process is enough).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace cdcsynth::fuzz {

inline const std::string& scratch() {
  static const std::string dir = [] {
    const std::string d = (std::filesystem::temp_directory_path() / ("cdcsynth-fuzz-" + std::to_string(::getpid()))).string();
    std::filesystem::create_directories(d);
    // The seeds' relative URDF paths (urdf/...) resolve as they do beside specs/.
    std::error_code ec;
    std::filesystem::create_directory_symlink(std::string(CDCSYNTH_SOURCE_DIR) + "/specs/urdf", d + "/urdf", ec);
    return d;
  }();
  return dir;
}

inline std::string write_scratch(const std::string& name, const std::string& bytes) {
  const std::string path = scratch() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

}  // namespace cdcsynth::fuzz
