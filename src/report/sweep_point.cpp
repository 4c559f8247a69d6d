// One point of a T_beta sweep, the options that define a sweep and its manifest.
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/model/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {
namespace {

using nlohmann::json;

json vec_json(const VecN& v) { return std::vector<double>(v.data(), v.data() + v.size()); }
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json bound_record(const BoundResult& b) {
  const BoundArgmax& a = b.argmax;
  return {{"value", finite_or_null(b.value)},
          {"vacuous", b.vacuous},
          {"evaluations", b.evaluations},
          {"argmax", {{"t", a.t}, {"q", vec_json(a.q)}, {"qd", vec_json(a.qd)}, {"s", vec_json(a.s)},
                      {"payload", a.payload}, {"relative", a.relative}}}};
}

json condition_record(const GainCondition& c) {
  return {{"lower", finite_or_null(c.lower)},
          {"upper", c.upper ? finite_or_null(*c.upper) : json(nullptr)},
          {"feasible", c.feasible}, {"contains_ko", c.contains_ko}, {"initial_ok", c.initial_ok},
          {"certified", c.certified()}, {"vacuous", c.vacuous}};
}

json metrics_record(const RunMetrics& m) {
  return {{"theta_max_deg", m.theta_max_deg}, {"theta_rms_deg", m.theta_rms_deg},
          {"tau_max_Nm", m.tau_max_Nm},       {"tau_rms_Nm", m.tau_rms_Nm},
          {"s_max", m.s_max},                 {"s_max_inf", m.s_max_inf},
          {"tau_variation_Nm", m.tau_variation_Nm}};
}

}  // namespace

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

std::string sweep_manifest(const Spec& spec, const std::string& spec_sha256, const SweepOptions& o) {
  json identity = {{"tool", "cdcsynth"},        {"version", CDCSYNTH_VERSION},
                   {"spec_name", spec.name},    {"spec_sha256", spec_sha256},
                   {"tbeta_s", o.tbeta},        {"payloads_kg", o.payloads},
                   {"controllers", o.controllers}, {"budget", o.budget},
                   {"seed", o.seed},            {"variants", {"paper", "tight", "split"}},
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
  const AnalysisResult a = run_analysis(spec, ao);
  json rec;
  rec["index"] = index;
  rec["tbeta_s"] = tb;
  for (const VariantAnalysis& va : a.runs.at(0).variants) {
    json v;
    v["bounds"] = {{"N", bound_record(va.N)}, {"M", bound_record(va.M)},
                   {"N_inf", bound_record(va.N_inf)}, {"M_inf", bound_record(va.M_inf)}};
    for (const GainCondition& c : va.conditions) v["conditions"][c.key] = condition_record(c);
    rec["variants"][to_string(va.variant)] = v;
  }
  rec["simulation"] = json::array();
  for (const SimulationCase& c : table_cases(spec, o.controllers, o.payloads, {tb})) {
    json run = {{"controller", c.controller}, {"payload_kg", c.payload_kg}};
    try {
      run["metrics"] = metrics_record(simulate(spec, c).metrics);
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
