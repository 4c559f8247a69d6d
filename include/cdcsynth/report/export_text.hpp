#pragma once
// The printout of `simulate --controller exported:DIR`: the exported C code's runs beside
// the built-in controller's, metric by metric, and the bound the analysis guarantees.
#include <string>
#include <vector>

#include "cdcsynth/sim/exported.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

/// Per payload: every Table II metric of both runs and their relative difference, then
/// max ||s|| (theorem1) or max ||s||_inf (theorem2) against gamma. `builtin[i]` and
/// `exported[i]` are the same case.
std::string exported_comparison_text(const ExportedInfo& info, const std::vector<RunResult>& builtin,
                                     const std::vector<RunResult>& exported, double gamma);

/// The largest relative difference |a - b| / max(|a|, |b|) over the Table II metrics (0 when both are 0).
double max_relative_difference(const RunMetrics& a, const RunMetrics& b);

}  // namespace cdcsynth
