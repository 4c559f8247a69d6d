// One point of a T_beta sweep, the options that define a sweep and its manifest.
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/schema/encode.hpp"
#include "cdcsynth/studies/sweep.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {
using nlohmann::json;

std::vector<double> parse_tbeta_range(const std::string& option, const std::string& text) {
  std::vector<std::string> parts;
  const char sep = text.find(':') != std::string::npos ? ':' : ',';
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, sep);) parts.push_back(item);
  auto duration = [&](const std::string& item) {
    const auto v = parse_duration(item);
    if (!v || !(*v > 0))
      throw InputError(option, "'" + item + "' is not a positive duration; write e.g. 5ms:100ms:5ms or 10ms,50ms");
    return *v;
  };
  std::vector<double> out;
  if (sep == ',') {
    for (const std::string& item : parts) out.push_back(duration(item));
    return out;
  }
  if (parts.size() != 3) throw InputError(option, "a range is FIRST:LAST:STEP, e.g. 5ms:100ms:5ms");
  const double first = duration(parts[0]), last = duration(parts[1]), step = duration(parts[2]);
  if (last < first) throw InputError(option, "LAST must not be below FIRST in " + text);
  const long count = checked_count((last - first) / step + 1e-9 + 1, limits::kMaxSweepPoints, option,
                                   "the number of points in " + text);
  // Each point from its index (no accumulated round-off), rounded to the nanosecond.
  for (long k = 0; k < count; ++k) out.push_back(std::round((first + k * step) * 1e9) / 1e9);
  return out;
}

std::pair<int, int> parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  int k = 0, n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t used = 0;
    k = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("K");
    n = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("N");
  } catch (const std::exception&) {
    throw InputError("--shard", "'" + text + "' is not K/N (e.g. 2/4: the second of four interleaved parts)");
  }
  if (n < 1 || k < 1 || k > n) throw InputError("--shard", "needs 1 <= K <= N, got " + text);
  return {k, n};
}

std::vector<size_t> shard_points(const SweepOptions& o) {
  std::vector<size_t> out;
  for (size_t i = static_cast<size_t>(o.shard_index - 1); i < o.tbeta.size(); i += o.shard_count) out.push_back(i);
  return out;
}

namespace {
// What the certification of every point depends on (null seconds: no wall-clock limit;
// decided_fraction: the budget share of a bound whose results already fail with the sampled
// bounds, 1 with --certify-all, so a sweep resumed with the other choice is refused, not mixed;
// decided_second_order: whether such a bound runs the second-order form; root_span_s: the span
// of t a root box of N, N_inf covers; second_order_matrix: whether M, M_inf run it too).
json certify_identity(const SweepOptions& o) {
  const CertifyOptions& c = o.certify_options;
  return {{"enabled", o.certify}, {"tol", c.tol}, {"boxes_per_bound", c.max_boxes},
          {"seconds_per_bound", std::isfinite(c.max_seconds) ? json(c.max_seconds) : json(nullptr)},
          {"decided_fraction", c.decided_fraction}, {"decided_second_order", c.decided_second_order},
          {"root_span_s", c.root_span}, {"second_order_matrix", c.second_order_matrix}};
}

// A record holds no clock and no per-cell columns: its bytes depend on the options and the
// point only (a resumed or merged sweep writes the same files), and 4 bounds x 3 variants x
// up to 400 cells would make a 5 ms record 0.4 MB. `worst_cell` stays.
void strip_bounds(json& rec) {
  for (auto& [v, variant] : rec["variants"].items())
    for (auto& [k, bound] : variant["bounds"].items()) {
      bound["certify_seconds"] = nullptr;
      bound.erase("cells");
    }
}
}  // namespace

std::string sweep_manifest(const Spec& spec, const std::string& spec_sha256, const SweepOptions& o) {
  json identity = {{"tool", "cdcsynth"},        {"version", CDCSYNTH_VERSION},
                   {"spec_name", spec.name},    {"spec_sha256", spec_sha256},
                   {"tbeta_s", o.tbeta},        {"payloads_kg", o.payloads},
                   {"controllers", o.controllers}, {"budget", o.budget},
                   {"seed", o.seed},            {"variants", lemma_variant_keys()},
                   {"certify", certify_identity(o)},
                   {"gains", {{"ko", spec.gains.ko}, {"ks", spec.gains.ks}, {"gamma", spec.gains.gamma},
                              {"delta", spec.gains.delta}}}};
  json m = {{"sweep", identity},
            {"spec_path", spec.path},
            {"shard", {{"index", o.shard_index}, {"count", o.shard_count}}}};
  return m.dump(2) + "\n";
}

std::string compute_sweep_point(const Spec& spec, const SweepOptions& o, size_t index) {
  const double tb = o.tbeta.at(index);
  AnalysisOptions ao;
  ao.tbeta = {tb};
  ao.budget = o.budget;
  ao.seed = o.seed;
  ao.threads = 1;  // the sweep parallelises over points, in processes (see run_sweep)
  ao.certify = o.certify;
  ao.certify_options = o.certify_options;
  const AnalysisResult a = run_analysis(run_inputs(spec), ao);
  // The record is the analysis of this T_beta in the one schema (docs/json.md), with the
  // point's index and its simulated runs.
  json rec = to_json(a.runs.at(0), a);
  strip_bounds(rec);
  rec["index"] = index;
  rec["tbeta_s"] = tb;
  rec["simulation"] = json::array();
  for (const SimulationCase& c : table_cases(run_inputs(spec), o.controllers, o.payloads, {tb})) {
    json run = to_json(c);
    try {
      run["metrics"] = to_json(simulate(run_inputs(spec), c).metrics);
      run["diverged"] = nullptr;
    } catch (const NumericalError& e) {
      run["metrics"] = nullptr;
      run["diverged"] = e.what();
    }
    rec["simulation"].push_back(run);
  }
  return rec.dump();
}

}  // namespace cdcsynth
