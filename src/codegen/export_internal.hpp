#pragma once
// Between the generator's files: the README written beside the code.
#include <string>

#include "cdcsynth/codegen/export.hpp"

namespace cdcsynth::codegen {

/// DIR/README.md: the certification (first line), the calling contract, the timing, the
/// memory, and the operation counts beside the paper's Table I and RNEA counts.
std::string readme_text(const Spec& spec, const ExportOptions& o, const GeneratedExport& g, bool theorem1,
                        bool cycloidal);

}  // namespace cdcsynth::codegen
