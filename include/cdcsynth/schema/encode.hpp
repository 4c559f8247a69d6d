#pragma once
// One JSON encoding per result type. `analyze --json`, `report.json`, the sweep's records
// (points.jsonl) and `simulate --json` all build their objects here, so the same result
// has the same keys everywhere; docs/json.md lists them.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

/// A finite number, or null (JSON has no inf or NaN).
nlohmann::json finite_json(double v);
nlohmann::json vector_json(const VecN& v);

/// A disturbance bound: value, unit, how it was found, where it was attained. The relative
/// parameter errors of the argmax are keyed by the uncertainty set's parameter names.
nlohmann::json to_json(const BoundResult& b, const UncertaintySet& u);
/// A gain condition on k_o, with its verdict for the gains' k_o; `proven` = false for one
/// from the sampled lower bounds ("from" says which, the verdict does not say "certified").
nlohmann::json to_json(const GainCondition& c, LemmaVariant variant, double ko, bool proven = true);
nlohmann::json to_json(const LemmaConstants& L, double gamma);
nlohmann::json to_json(const ProposedGains& g, double rho);
/// A variant's two neighbourhoods: the 2-norm set (Theorem 1) and the per-joint box (Theorem 2).
nlohmann::json neighbourhood_json(const Neighbourhood& ball, const Neighbourhood& box);
/// One variant at one T_beta: {neighbourhood, bounds: {N, M, N_inf, M_inf}, conditions: {key: ...}}.
nlohmann::json to_json(const VariantAnalysis& va, const AnalysisResult& r);
/// One T_beta: {tbeta_s, tbeta_ms, variants: {name: ...}}.
nlohmann::json to_json(const TbetaAnalysis& run, const AnalysisResult& r);
/// The whole analysis (`analyze --json`, report.json's "analysis"); with "nominal" when computed.
nlohmann::json to_json(const AnalysisResult& r);
/// The bounds at the nominal point (nominal.hpp): {payload_kg, note, none_possible,
/// none_possible_tbeta_s, failures: [...], runs: [...], what_if: [...]} (docs/json.md).
nlohmann::json to_json(const NominalCheck& n);

/// A URDF body as the file writes it: {joint, link, origin_xyz_m, origin_rpy_rad, axis,
/// inertial: {mass_kg, origin_xyz_m, origin_rpy_rad, inertia_kgm2: [ixx, ixy, ixz, iyy, iyz,
/// izz]} | null, merged: [text], merged_mass_kg, merged_com_m, merged_inertia_kgm2} (the merged
/// values in the link's own frame, the inertia about merged_com_m, same order).
nlohmann::json to_json(const UrdfBodySource& s);

/// One metric of RunMetrics: JSON key, printed label, unit and the member it reads.
struct MetricField {
  const char* key;
  const char* label;
  const char* unit;
  double RunMetrics::*member;
  enum Where { TableII, Extra, JsonOnly } where;
};
/// Every scalar metric in one order: the four of Table II, then the extra printed ones,
/// then those only the JSON carries.
const std::vector<MetricField>& metric_fields();
/// The metric with this key; throws InputError (field "metric") for an unknown key.
const MetricField& metric_field(const std::string& key);
nlohmann::json to_json(const RunMetrics& m);
/// A simulated run: {controller, payload_kg, tbeta_s, tbeta_ms, interpolate_feedforward}.
nlohmann::json to_json(const SimulationCase& c);

}  // namespace cdcsynth
