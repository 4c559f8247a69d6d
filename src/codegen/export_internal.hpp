#pragma once
// Between the generator's files: the README written beside the code.
#include <ostream>
#include <string>

#include "c_emitter.hpp"
#include "cdcsynth/codegen/export.hpp"

namespace cdcsynth::codegen {

/// DIR/README.md: the certification (first line), the calling contract, the timing, the
/// memory, and the operation counts beside the paper's Table I and RNEA counts.
std::string readme_text(const RunInputs& run, const ExportOptions& o, const GeneratedExport& g, bool theorem1,
                        bool cycloidal);

/// cdc_controller.h.
std::string header_text(const RunInputs& run, const ExportOptions& o, const GeneratedExport& g, bool cycloidal);

/// --feedforward online's cdc_latch (and the constants it needs), counted into `ops`.
void emit_online_latch(CEmitter& em, std::ostream& c, const RunInputs& run, double T, long traj_ticks, bool cycloidal,
                       bool combined, OpCount& ops);

}  // namespace cdcsynth::codegen
