// Fuzzes the spec loader (YAML -> Spec, with every validation): any input must give a Spec
// or an InputError, never a crash, a sanitizer report or another exception type.
// Seeds: specs/*.yaml (scripts/fuzz).
#include <cstddef>
#include <cstdint>
#include <string>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Beside the seeds' relative URDF paths: specs/urdf/... is resolved against the scratch folder.
  const std::string path = cdcsynth::fuzz::write_scratch("spec.yaml", text);
  try {
    const cdcsynth::Spec spec = cdcsynth::load_spec(path);
    (void)spec;
  } catch (const cdcsynth::InputError&) {
  }
  return 0;
}
