#pragma once
// A T_beta sweep's tables and plots: sweep.csv, sweep.json, the summary printed at the end and
// the sweep_*.svg, all functions of the manifest and the records only (no clock, no
// scheduling). The work (the points, the store, resume, shards, merge) is studies/sweep.hpp;
// the command draws these once it returns, as `report` draws after the analysis.
#include <string>
#include <vector>

#include "cdcsynth/studies/sweep.hpp"

namespace cdcsynth {

/// The CSV header (columns from the manifest: bounds, conditions, then the simulated
/// metrics per payload and controller) and one record's row, each ending in a newline.
std::string sweep_csv_header(const std::string& manifest);
std::string sweep_csv_row(const std::string& record);
/// Header + rows sorted by point index.
std::string sweep_csv(const std::string& manifest, const std::vector<std::string>& records);
/// sweep.csv as the runner keeps it while points finish (SweepRun::table).
const SweepRowTable& sweep_csv_table();
/// sweep.json: identity, records in point order, largest certified T_beta per result (from the
/// proven upper bounds; absent for a --no-certify sweep) and the largest the sampled bounds
/// would allow (largest_sampled_optimistic).
std::string sweep_json(const std::string& manifest, const std::vector<std::string>& records);
/// The human-readable summary printed at the end: the largest T_beta at which each
/// result is certified (upper bounds), apart the one the sampled bounds would allow, and
/// where simulation keeps ||s|| <= gamma.
std::string sweep_summary(const std::string& sweep_json_text);

/// Draws sweep_bounds.svg, sweep_ko.svg and sweep_error.svg from sweep.json's text.
void sweep_plots(const std::string& dir, const std::string& sweep_json_text);

struct SweepTables {
  std::string summary;   // sweep_summary(), after which part of the sweep a shard holds
  bool plotted = false;  // the sweep_*.svg were drawn (not when plots is off, nor with no point)
};

/// Writes sweep.csv, sweep.json and (plots) the sweep_*.svg of what run_sweep() or
/// merge_sweeps() left in `dir`, each whole or not at all.
SweepTables write_sweep_tables(const std::string& dir, const SweepOutcome& outcome, bool plots);

}  // namespace cdcsynth
