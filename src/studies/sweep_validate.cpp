// Checked reading of the JSON a sweep folder holds (manifest.json, points.jsonl, sweep.json):
// every key the sweep's code later reads with nlohmann's unchecked operator[] is checked
// here first, with its type, so that a file edited by hand, cut short or copied from
// another sweep gives exit 2 naming the file and the key (or costs only its own record),
// never undefined behaviour.
#include <cmath>
#include <nlohmann/json.hpp>

#include "cdcsynth/analysis/conditions.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/io/sha256.hpp"
#include "cdcsynth/studies/sweep.hpp"
#include "sweep_store.hpp"

namespace cdcsynth::sweep_files {
namespace {

using nlohmann::json;
using namespace sweep_keys;


// A problem found at `path` (a dotted key path inside the file).
struct Bad {
  std::string path, what;
};

bool number_or_null(const json& j) { return j.is_number() || j.is_null(); }

// j[key] when j is an object holding key with a value that `ok` accepts; Bad otherwise.
template <class Ok>
const json& need(const json& j, const std::string& key, const std::string& path, const char* expected, Ok ok) {
  const std::string where = path.empty() ? key : path + "." + key;
  if (!j.is_object() || !j.contains(key)) throw Bad{where, std::string("missing (expected ") + expected + ")"};
  const json& v = j.at(key);
  if (!ok(v)) throw Bad{where, std::string("expected ") + expected};
  return v;
}
const json& need_object(const json& j, const std::string& key, const std::string& path) {
  return need(j, key, path, "an object", [](const json& v) { return v.is_object(); });
}
const json& need_array(const json& j, const std::string& key, const std::string& path) {
  return need(j, key, path, "a list", [](const json& v) { return v.is_array(); });
}
double need_number(const json& j, const std::string& key, const std::string& path) {
  return need(j, key, path, "a finite number", [](const json& v) { return v.is_number() && std::isfinite(v.get<double>()); })
      .get<double>();
}
void need_number_or_null(const json& j, const std::string& key, const std::string& path) {
  need(j, key, path, "a number or null", number_or_null);
}

void check_identity_(const json& id) {
  for (const char* k : {"tool", "version", "spec_name", "spec_sha256"})
    need(id, k, "sweep", "a string", [](const json& v) { return v.is_string(); });
  const json& tbeta = need_array(id, "tbeta_s", "sweep");
  if (tbeta.empty() || tbeta.size() > static_cast<size_t>(limits::kMaxSweepPoints))
    throw Bad{"sweep.tbeta_s", "expected 1.." + std::to_string(limits::kMaxSweepPoints) + " points"};
  for (const json& t : tbeta)
    if (!t.is_number() || !(t.get<double>() > 0)) throw Bad{"sweep.tbeta_s", "expected positive numbers (s)"};
  for (const json& p : need_array(id, "payloads_kg", "sweep"))
    if (!p.is_number()) throw Bad{"sweep.payloads_kg", "expected numbers (kg)"};
  for (const json& c : need_array(id, "controllers", "sweep"))
    if (!c.is_string()) throw Bad{"sweep.controllers", "expected names"};
  need(id, "budget", "sweep", "an integer", [](const json& v) { return v.is_number_integer(); });
  need(id, "seed", "sweep", "an integer", [](const json& v) { return v.is_number_integer(); });
  const json& gains = need_object(id, "gains", "sweep");
  for (const char* g : {"ko", "ks", "gamma", "delta"}) need_number(gains, g, "sweep.gains");
  // A sweep written before certification has no "certify" (it differs from every new one).
  if (id.contains("certify")) {
    const json& c = need_object(id, "certify", "sweep");
    need(c, "enabled", "sweep.certify", "true or false", [](const json& v) { return v.is_boolean(); });
    need_number(c, "tol", "sweep.certify");
    need(c, "boxes_per_bound", "sweep.certify", "an integer", [](const json& v) { return v.is_number_integer(); });
    need_number_or_null(c, "seconds_per_bound", "sweep.certify");
    // Absent in a sweep written before decided bounds (it then differs from every new one).
    if (c.contains("decided_fraction")) need_number(c, "decided_fraction", "sweep.certify");
    if (c.contains("root_span_s")) need_number(c, "root_span_s", "sweep.certify");
    if (c.contains("decided_second_order"))
      need(c, "decided_second_order", "sweep.certify", "true or false", [](const json& v) { return v.is_boolean(); });
    if (c.contains("second_order_matrix"))
      need(c, "second_order_matrix", "sweep.certify", "true or false", [](const json& v) { return v.is_boolean(); });
  }
}

bool certifies(const json& id) { return id.contains("certify") && id.at("certify").at("enabled").get<bool>(); }

void check_record_(const json& r, const json& id, const std::string& hash) {
  if (!r.is_object()) throw Bad{"", "a record is a JSON object"};
  const json& mine = need(r, "sweep_id", "", "a string", [](const json& v) { return v.is_string(); });
  if (mine != hash) throw Bad{"sweep_id", "belongs to another sweep (" + mine.get<std::string>() + ", not " + hash + ")"};
  const json& tbeta = id.at("tbeta_s");
  const json& index = need(r, "index", "", "an integer", [](const json& v) { return v.is_number_unsigned(); });
  const size_t i = index.get<size_t>();
  if (i >= tbeta.size()) throw Bad{"index", std::to_string(i) + " is outside this sweep's " + std::to_string(tbeta.size()) + " points"};
  if (need_number(r, "tbeta_s", "") != tbeta[i].get<double>())
    throw Bad{"tbeta_s", "differs from the manifest's T_beta of point " + std::to_string(i)};
  const json& variants = need_object(r, "variants", "");
  for (const char* v : kVariants) {
    const std::string vp = std::string("variants.") + v;
    const json& variant = need_object(variants, v, "variants");
    const json& bounds = need_object(variant, "bounds", vp);
    for (const char* b : kBounds) {
      const json& bound = need_object(bounds, b, vp + ".bounds");
      need_number_or_null(bound, "value", vp + ".bounds." + b);
      need_number_or_null(bound, "upper", vp + ".bounds." + b);
    }
    const json& conditions = need_object(variant, "conditions", vp);
    for (const ResultInfo& result : result_infos()) {
      const char* c = result.key;
      const std::string cp = vp + ".conditions." + c;
      const json& cond = need_object(conditions, c, vp + ".conditions");
      need_number_or_null(cond, "lower", cp);
      need_number_or_null(cond, "upper", cp);
      need(cond, "certified", cp, "true or false", [](const json& v) { return v.is_boolean(); });
      need(cond, "sampled_pass", cp, "true or false", [](const json& v) { return v.is_boolean(); });
    }
  }
  // One run per payload (outer) and controller (inner), in the order of table_cases().
  const json& sim = need_array(r, "simulation", "");
  const json &payloads = id.at("payloads_kg"), &controllers = id.at("controllers");
  if (sim.size() != payloads.size() * controllers.size())
    throw Bad{"simulation", "expected " + std::to_string(payloads.size() * controllers.size()) + " runs"};
  for (size_t k = 0; k < sim.size(); ++k) {
    const std::string sp = "simulation[" + std::to_string(k) + "]";
    const json& run = sim[k];
    if (need(run, "controller", sp, "a name", [](const json& v) { return v.is_string(); }) != controllers[k % controllers.size()] ||
        need_number(run, "payload_kg", sp) != payloads[k / controllers.size()].get<double>())
      throw Bad{sp, "is not the run of this sweep's controller and payload"};
    const json& m = need(run, "metrics", sp, "an object or null", [](const json& v) { return v.is_object() || v.is_null(); });
    // A run that did not diverge has every metric (the CSV, sweep.json and the plots read them).
    if (m.is_object())
      for (const char* metric : kMetrics) need_number(m, metric, sp + ".metrics");
  }
}

}  // namespace

std::string identity_hash(const json& identity) { return sha256_hex(identity.dump()).substr(0, 16); }

void check_manifest(const json& m, const std::string& file) {
  try {
    check_identity_(need_object(m, "sweep", ""));
    const json& shard = need_object(m, "shard", "");
    auto integer = [](const json& v) { return v.is_number_integer(); };
    const long k = need(shard, "index", "shard", "an integer", integer).get<long>();
    const long n = need(shard, "count", "shard", "an integer", integer).get<long>();
    if (n < 1 || k < 1 || k > n) throw Bad{"shard", "needs 1 <= index <= count"};
  } catch (const Bad& b) {
    throw InputError(file, 0, b.path, b.what + "; this folder is not a sweep cdcsynth wrote");
  }
}

std::string record_problem(const json& record, const json& identity, const std::string& hash) {
  try {
    check_record_(record, identity, hash);
    return "";
  } catch (const Bad& b) {
    return (b.path.empty() ? "" : b.path + ": ") + b.what;
  }
}

void check_sweep_json(const json& s, const std::string& file) {
  try {
    const json& id = need_object(s, "sweep", "");
    check_identity_(id);
    const std::string hash = identity_hash(id);
    const json& points = need_array(s, "points", "");
    for (size_t k = 0; k < points.size(); ++k) {
      try {
        check_record_(points[k], id, hash);
      } catch (const Bad& b) {
        throw Bad{"points[" + std::to_string(k) + "]" + (b.path.empty() ? "" : "." + b.path), b.what};
      }
    }
    // largest_certified only when the sweep proved upper bounds (--no-certify certifies nothing).
    std::vector<std::string> summaries{"largest_sampled_optimistic"};
    if (certifies(id)) summaries.push_back("largest_certified");
    for (const std::string& key : summaries) {
      const json& largest = need_object(s, key, "");
      for (const char* v : kVariants)
        for (const ResultInfo& result : result_infos()) {
          const char* c = result.key;
          const std::string p = key + "." + v + "." + c;
          const json& r = need_object(need_object(largest, v, key), c, key + "." + v);
          need_number_or_null(r, "largest_tbeta_s", p);
          need_number_or_null(r, "up_to_s", p);
          need(r, "passing_points", p, "an integer", [](const json& x) { return x.is_number_integer(); });
        }
    }
    if (s.contains("simulation_within_gamma")) {
      for (const auto& [name, r] : need_object(s, "simulation_within_gamma", "").items()) {
        const std::string p = "simulation_within_gamma." + name;
        need(r, "metric", p, "a name", [](const json& x) { return x.is_string(); });
        need_number_or_null(need_object(r, "every_payload", p), "up_to_s", p + ".every_payload");
        for (const json& q : need_array(r, "by_payload", p)) {
          need_number(q, "payload_kg", p + ".by_payload");
          need_number_or_null(q, "up_to_s", p + ".by_payload");
        }
      }
    }
    need(s, "note", "", "a string", [](const json& x) { return x.is_string(); });
  } catch (const Bad& b) {
    throw InputError(file, 0, b.path, b.what);
  }
}

}  // namespace cdcsynth::sweep_files
