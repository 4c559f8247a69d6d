// A sweep's records as CSV, as sweep.json and as the summary printed at the end. All three
// are functions of the manifest and the records only (no clock, no scheduling).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/analysis/conditions.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/report/sweep.hpp"

namespace cdcsynth {
namespace {

using nlohmann::json;
using namespace sweep_keys;


// null stands for +infinity in interval ends (no upper side, or an empty corollary).
std::string cell(const json& v, const char* null_text) {
  if (v.is_null()) return null_text;
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v.get<double>());
  return buf;
}

std::string payload_tag(double kg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", kg);
  return std::string("p") + buf + "kg";
}

std::vector<json> parsed(const std::vector<std::string>& records) {
  std::vector<json> out;
  for (const std::string& r : records) out.push_back(json::parse(r));
  return out;
}

// The claim each proposed controller's theorem makes about s: ||s|| <= gamma (Theorem 1,
// 2-norm) or ||s||_inf <= gamma (Theorem 2).
const char* s_metric(const std::string& controller) {
  return controller_info(controller).infinity_norm ? "s_max_inf" : "s_max";
}

// Whether the sweep proved upper bounds (a manifest of before certification has no key).
bool certifies(const json& identity) {
  return identity.contains("certify") && identity["certify"]["enabled"].get<bool>();
}

// Largest T_beta, and the end of the run of passing points from the smallest T_beta.
json largest(const std::vector<std::pair<double, bool>>& sorted_pass) {
  json out = {{"largest_tbeta_s", nullptr}, {"up_to_s", nullptr}, {"passing_points", 0}};
  bool contiguous = true;
  int count = 0;
  for (const auto& [tb, pass] : sorted_pass) {
    if (pass) {
      out["largest_tbeta_s"] = tb;
      ++count;
      if (contiguous) out["up_to_s"] = tb;
    } else {
      contiguous = false;
    }
  }
  out["passing_points"] = count;
  return out;
}

}  // namespace

std::string sweep_csv_header(const std::string& manifest) {
  const json id = json::parse(manifest)["sweep"];
  std::ostringstream o;
  // Bounds: the attained (sampled) lower and the proven upper ("inf": none proven). Conditions:
  // the k_o interval and `certified` from the upper bounds (from the lower ones with
  // --no-certify, and then certified is 0), `sampled_pass` from the lower bounds (optimistic).
  o << "index,tbeta_s";
  for (const char* v : kVariants)
    for (const char* b : kBounds) o << "," << v << "_" << b << "_lower," << v << "_" << b << "_upper";
  for (const char* v : kVariants)
    for (const ResultInfo& r : result_infos()) {
      const char* c = r.key;
      o << "," << v << "_" << c << "_lower," << v << "_" << c << "_upper," << v << "_" << c << "_certified," << v
        << "_" << c << "_sampled_pass";
    }
  // The order of table_cases(): payloads outer, controllers inner.
  for (const json& kg : id["payloads_kg"])
    for (const json& name : id["controllers"])
      for (const char* m : kMetrics) o << "," << name.get<std::string>() << "_" << payload_tag(kg) << "_" << m;
  o << "\n";
  return o.str();
}

std::string sweep_csv_row(const std::string& record) {
  const json r = json::parse(record);
  std::ostringstream o;
  o << r["index"].get<size_t>() << "," << cell(r["tbeta_s"], "nan");
  for (const char* v : kVariants)
    for (const char* b : kBounds) {
      const json& bound = r["variants"][v]["bounds"][b];
      o << "," << cell(bound["value"], "nan") << "," << cell(bound["upper"], "inf");
    }
  for (const char* v : kVariants)
    for (const ResultInfo& c : result_infos()) {
      const json& k = r["variants"][v]["conditions"][c.key];
      o << "," << cell(k["lower"], "inf") << "," << cell(k["upper"], "inf") << "," << cell(k["certified"], "0") << ","
        << cell(k["sampled_pass"], "0");
    }
  for (const json& run : r["simulation"])
    for (const char* m : kMetrics) o << "," << (run["metrics"].is_null() ? "diverged" : cell(run["metrics"][m], "nan"));
  o << "\n";
  return o.str();
}

std::string sweep_csv(const std::string& manifest, const std::vector<std::string>& records) {
  std::vector<std::pair<size_t, std::string>> rows;
  for (const std::string& r : records) rows.push_back({json::parse(r)["index"].get<size_t>(), sweep_csv_row(r)});
  std::sort(rows.begin(), rows.end());
  std::string out = sweep_csv_header(manifest);
  for (const auto& row : rows) out += row.second;
  return out;
}

const SweepRowTable& sweep_csv_table() {
  struct Csv final : SweepRowTable {
    const char* file_name() const override { return "sweep.csv"; }
    std::string whole(const std::string& manifest, const std::vector<std::string>& records) const override {
      return sweep_csv(manifest, records);
    }
    std::string row(const std::string& record) const override { return sweep_csv_row(record); }
  };
  static const Csv csv;
  return csv;
}

std::string sweep_json(const std::string& manifest, const std::vector<std::string>& records) {
  const json m = json::parse(manifest);
  std::vector<json> recs = parsed(records);
  std::sort(recs.begin(), recs.end(), [](const json& a, const json& b) { return a["index"] < b["index"]; });
  std::vector<size_t> by_tbeta(recs.size());
  for (size_t i = 0; i < recs.size(); ++i) by_tbeta[i] = i;
  std::stable_sort(by_tbeta.begin(), by_tbeta.end(),
                   [&](size_t a, size_t b) { return recs[a]["tbeta_s"].get<double>() < recs[b]["tbeta_s"].get<double>(); });
  const double gamma = m["sweep"]["gains"]["gamma"];
  json out;
  out["sweep"] = m["sweep"];
  const bool proven = certifies(m["sweep"]);
  out["note"] = std::string(proven ? "bounds: lower (value: sampled, attained) and upper (proven by interval branch and "
                                     "bound); largest_certified and each condition's 'certified' come from the upper "
                                     "bounds, largest_sampled_optimistic and 'sampled_pass' from the lower ones (an "
                                     "optimistic T_beta: it holds only if the sampled maxima are the true ones)"
                                   : "sampled only (--no-certify): N, M, N_inf, M_inf are LOWER bounds of the true "
                                     "maxima, nothing is certified; largest_sampled_optimistic is what the sampled "
                                     "bounds would allow") +
                "; simulated metrics use the spec's true_plant point";
  out["units"] = {{"tbeta_s", "s"}, {"N", "rad/s^2"}, {"N_inf", "rad/s^2"}, {"M", "1"}, {"M_inf", "1"},
                  {"lower", "rad/s^2"}, {"upper", "rad/s^2 (null: unbounded)"}, {"theta_max_deg", "deg"},
                  {"theta_rms_deg", "deg"}, {"tau_max_Nm", "N m"}, {"tau_rms_Nm", "N m"}, {"s_max", "rad/s"},
                  {"s_max_inf", "rad/s"}, {"tau_variation_Nm", "N m"}};
  for (const char* v : kVariants)
    for (const ResultInfo& r : result_infos()) {
      const char* c = r.key;
      std::vector<std::pair<double, bool>> pass, sampled;
      for (size_t i : by_tbeta) {
        const json& cond = recs[i]["variants"][v]["conditions"][c];
        pass.push_back({recs[i]["tbeta_s"], cond["certified"].get<bool>()});
        sampled.push_back({recs[i]["tbeta_s"], cond["sampled_pass"].get<bool>()});
      }
      if (proven) out["largest_certified"][v][c] = largest(pass);
      out["largest_sampled_optimistic"][v][c] = largest(sampled);
    }
  if (!recs.empty()) {
    std::vector<std::string> controllers;
    for (const json& run : recs[0]["simulation"]) {
      const std::string name = run["controller"];
      if (std::find(controllers.begin(), controllers.end(), name) == controllers.end()) controllers.push_back(name);
    }
    std::vector<double> payloads;
    for (const json& run : recs[0]["simulation"])
      if (std::find(payloads.begin(), payloads.end(), run["payload_kg"].get<double>()) == payloads.end())
        payloads.push_back(run["payload_kg"]);
    for (const std::string& name : controllers) {
      // within(kg): ||s|| <= gamma at this payload (NaN: at every payload).
      auto within = [&](size_t i, double kg) {
        bool ok = true;
        for (const json& run : recs[i]["simulation"])
          if (run["controller"] == name && (std::isnan(kg) || run["payload_kg"].get<double>() == kg))
            ok = ok && !run["metrics"].is_null() && run["metrics"][s_metric(name)].get<double>() <= gamma;
        return ok;
      };
      json entry;
      std::vector<std::pair<double, bool>> pass;
      for (size_t i : by_tbeta) pass.push_back({recs[i]["tbeta_s"], within(i, NAN)});
      entry["every_payload"] = largest(pass);
      entry["metric"] = s_metric(name);
      entry["by_payload"] = json::array();
      for (double kg : payloads) {
        pass.clear();
        for (size_t i : by_tbeta) pass.push_back({recs[i]["tbeta_s"], within(i, kg)});
        json one = largest(pass);
        one["payload_kg"] = kg;
        entry["by_payload"].push_back(one);
      }
      out["simulation_within_gamma"][name] = entry;
    }
  }
  out["points"] = recs;
  return out.dump(1) + "\n";
}

std::string sweep_summary(const std::string& text) {
  const json j = json::parse(text);
  auto at = [](const json& v) { return v.is_null() ? std::string("none") : format_duration(v.get<double>()); };
  std::ostringstream o;
  const bool proven = j.contains("largest_certified");
  auto table = [&](const json& largest_of) {
    o << "  variant result      largest  up to    (points)\n";
    for (const char* v : kVariants)
      for (const ResultInfo& result : result_infos()) {
        const char* c = result.key;
        const json& r = largest_of[v][c];
        char line[160];
        std::snprintf(line, sizeof line, "  %-7s %-11s %-8s %-8s (%d)\n", v, c, at(r["largest_tbeta_s"]).c_str(),
                      at(r["up_to_s"]).c_str(), r["passing_points"].get<int>());
        o << line;
      }
  };
  const std::string over = " (k_o = " + format_number(j["sweep"]["gains"]["ko"].get<double>()) + " rad/s^2), over " +
                           std::to_string(j["points"].size()) + " points; 'up to' = every smaller T_beta passes too:\n";
  if (proven) {
    o << "Certified (with proven upper bounds of N, M, N_inf, M_inf): largest T_beta at which each result certifies "
         "the spec's gains" << over;
    table(j["largest_certified"]);
  } else {
    o << "Nothing certified (--no-certify: no upper bounds were computed).\n";
  }
  o << "Sampled (optimistic, not certified: holds only if the sampled maxima are the true ones): largest T_beta at "
       "which each result passes with the sampled lower bounds" << over;
  table(j["largest_sampled_optimistic"]);
  o << "Simulation (the spec's true_plant, every payload) keeps the theorem's ||s|| within gamma = "
    << j["sweep"]["gains"]["gamma"].get<double>() << " rad/s:\n";
  if (j.contains("simulation_within_gamma"))
    for (const auto& [name, r] : j["simulation_within_gamma"].items()) {
      o << "  " << name << " (" << r["metric"].get<std::string>() << "): every payload up to "
        << at(r["every_payload"]["up_to_s"]) << ";";
      for (const json& p : r["by_payload"])
        o << " " << p["payload_kg"].get<double>() << " kg up to " << at(p["up_to_s"]) << ";";
      o << "\n";
    }
  o << "(sampled: " << j["sweep"]["budget"].get<long>() << " evaluations per bound";
  if (proven) {
    const json& c = j["sweep"]["certify"];
    o << "; certified: tol " << format_number(100 * c["tol"].get<double>()) << " %, " << c["boxes_per_bound"].get<long>()
      << " boxes per bound" << (c["seconds_per_bound"].is_number() ? ", " + format_number(c["seconds_per_bound"].get<double>()) + " s per bound" : "");
  }
  o << ")\n";
  return o.str();
}

SweepTables write_sweep_tables(const std::string& dir, const SweepOutcome& outcome, bool plots) {
  namespace fs = std::filesystem;
  write_file_atomic((fs::path(dir) / "sweep.csv").string(), sweep_csv(outcome.manifest, outcome.records));
  const std::string text = sweep_json(outcome.manifest, outcome.records);
  write_file_atomic((fs::path(dir) / "sweep.json").string(), text);
  SweepTables out;
  out.plotted = plots && !outcome.records.empty();
  if (out.plotted) sweep_plots(dir, text);
  out.summary = sweep_summary(text);
  const json m = json::parse(outcome.manifest);
  const int k = m["shard"]["index"], n = m["shard"]["count"];
  if (n > 1)
    out.summary = "shard " + std::to_string(k) + "/" + std::to_string(n) + " only (" +
                  std::to_string(outcome.records.size()) + " of " + std::to_string(m["sweep"]["tbeta_s"].size()) +
                  " points); cdcsynth merge gives the whole sweep\n" + out.summary;
  return out;
}

}  // namespace cdcsynth
