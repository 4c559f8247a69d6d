// Fuzzes the URDF loader through its public entry point (load_urdf): any input must give a
// robot description or an InputError. Seeds: specs/urdf/*.urdf (scripts/fuzz).
#include <cstddef>
#include <cstdint>
#include <string>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path =
      cdcsynth::fuzz::write_scratch("robot.urdf", std::string(reinterpret_cast<const char*>(data), size));
  try {
    const cdcsynth::RobotDescription robot = cdcsynth::load_urdf(path, "fuzz.yaml", 1);
    (void)robot;
  } catch (const cdcsynth::InputError&) {
  }
  return 0;
}
