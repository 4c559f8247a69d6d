#pragma once
// SHA-256 (FIPS 180-4) for the reproducibility header of reports and the manifest of
// sweeps: a report names the exact spec it was computed from. Implemented here because
// the project takes no crypto dependency for one hash of a small file.
#include <string>

namespace cdcsynth {

/// Lower-case hex digest of `bytes`.
std::string sha256_hex(const std::string& bytes);

/// Digest of a file's bytes. Throws InputError (field "spec") when it cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace cdcsynth
