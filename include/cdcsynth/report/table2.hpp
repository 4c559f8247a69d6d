#pragma once
// Results arranged as the paper's Table II: one column per (controller, T_beta), one block
// of rows per payload; and the same grid as Markdown beside a reference (the paper's
// values), cell by cell with the ratio ours / reference.
#include <map>
#include <tuple>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/schema/encode.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

struct ResultGrid {
  struct Column {
    std::string controller;
    std::optional<double> tbeta_s;
    std::string label;  // "ctm", "theorem1 T_beta=10 ms"
  };
  std::vector<Column> columns;       // in order of first appearance
  std::vector<double> payloads;      // kg, in order of first appearance
  std::vector<std::vector<const RunResult*>> cells;  // [payload][column], null when not run
};
ResultGrid make_grid(const std::vector<RunResult>& runs);

/// The metrics of metric_fields() (encode.hpp) printed in the tables: the four of Table II,
/// then max ||s||, max ||s||_inf, max ||x - x_d||, TV(tau).
std::vector<MetricField> table_metrics();
std::vector<MetricField> extra_metrics();

/// Reference values keyed by (payload kg, metric key, controller, T_beta in ms or -1).
using ReferenceKey = std::tuple<double, std::string, std::string, double>;
using TableReference = std::map<ReferenceKey, double>;
/// Reads whitespace-separated rows `payload_kg metric controller tbeta_ms value` ('-' for
/// no T_beta; '#' starts a comment). Throws InputError naming the file and line.
TableReference load_table_reference(const std::string& path);

/// Markdown: per payload and metric, every column with ours, the reference and the ratio
/// (when a reference is given), then the extra metrics of ours.
std::string table2_markdown(const std::vector<RunResult>& runs, const TableReference* reference,
                            const std::string& title);

}  // namespace cdcsynth
