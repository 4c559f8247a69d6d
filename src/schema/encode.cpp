#include "cdcsynth/schema/encode.hpp"

#include <cmath>

#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

using nlohmann::json;

json finite_json(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json vector_json(const VecN& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

namespace {
bool is_acceleration(BoundKind k) { return k == BoundKind::N || k == BoundKind::N_inf; }

json cells_json(const std::vector<CellBound>& cells) {
  json sample = json::array(), t_lo = json::array(), t_hi = json::array(), lower = json::array(),
       upper = json::array();
  for (const CellBound& c : cells) {
    sample.push_back(c.sample), t_lo.push_back(c.t_lo), t_hi.push_back(c.t_hi);
    lower.push_back(c.lower), upper.push_back(finite_json(c.upper));
  }
  return {{"sample", sample}, {"t_lo_s", t_lo}, {"t_hi_s", t_hi}, {"lower", lower}, {"upper", upper}};
}

json worst_cell_json(const std::vector<CellBound>& cells) {
  // The cell whose proven upper bound is the bound's (the largest; the first of equals); none
  // when some cell has no finite upper bound (then nothing is proven: upper is null).
  if (cells.empty()) return nullptr;
  size_t w = 0;
  for (size_t k = 0; k < cells.size(); ++k) {
    if (!std::isfinite(cells[k].upper)) return nullptr;
    if (cells[k].upper > cells[w].upper) w = k;
  }
  const CellBound& c = cells[w];
  const double gap = c.lower > 0 ? (c.upper - c.lower) / c.lower : INFINITY;
  return {{"sample", c.sample}, {"t_lo_s", c.t_lo}, {"t_hi_s", c.t_hi}, {"lower", c.lower},
          {"upper", finite_json(c.upper)}, {"gap", finite_json(gap)}};
}
}  // namespace

json to_json(const BoundResult& b, const UncertaintySet& u) {
  const BoundArgmax& a = b.argmax;
  json relative = json::object();
  for (int k = 0; k < u.size() && k < int(a.relative.size()); ++k) relative[u.parameters[k].name()] = a.relative[k];
  json history = json::array();
  for (const ConvergencePoint& c : b.history) history.push_back({{"evaluations", c.evaluations}, {"best", c.best}});
  return {{"kind", to_string(b.kind)},
          {"value", finite_json(b.value)},
          {"unit", is_acceleration(b.kind) ? "rad/s^2" : "1"},
          {"lower_bound_of_true_maximum", true},
          {"vacuous", b.vacuous},
          {"sampled", finite_json(b.sampled)},
          {"evaluations", b.evaluations},
          {"sample_evaluations", b.sample_evaluations},
          {"best_at", b.best_at},
          {"refinement", b.refinement},
          {"restarts", b.restarts},
          {"history", history},
          {"argmax", {{"t", a.t}, {"held_sample", a.sample}, {"q", vector_json(a.q)}, {"qd", vector_json(a.qd)},
                      {"e", vector_json(a.e)}, {"edot", vector_json(a.edot)}, {"s", vector_json(a.s)},
                      {"payload_kg", a.payload}, {"relative", relative}}},
          // Certification (certify.hpp): lower = value (attained at argmax), upper proven.
          {"lower", finite_json(b.value)},
          {"upper", finite_json(b.upper)},
          {"gap", finite_json(b.gap)},
          {"boxes", b.boxes},
          {"certify_seconds", b.certify_seconds},
          {"status", b.certify_status},
          {"status_note", b.certify_note},
          // Per held-sample cell: columns of equal length, time order (docs/json.md).
          {"cells", cells_json(b.cells)},
          {"worst_cell", worst_cell_json(b.cells)}};
}

json to_json(const GainCondition& c, LemmaVariant variant, double ko, bool proven) {
  return {{"key", c.key},
          {"label", c.label},
          {"lower", finite_json(c.lower)},
          {"upper", c.upper ? finite_json(*c.upper) : json(nullptr)},
          {"unit", "rad/s^2"},
          {"feasible", c.feasible},
          {"contains_ko", c.contains_ko},
          {"initial_ok", c.initial_ok},
          // Only a condition from proven upper bounds is ever called certified; whether the
          // sampled lower bounds pass is "sampled_pass" (added by the variant's encoder).
          {"certified", proven && c.certified()},
          {"from", proven ? "upper bounds" : "sampled lower bounds"},
          {"vacuous", c.vacuous},
          {"empty_because", c.empty_because},
          {"initial_note", c.initial_note},
          {"verdict", verdict(c, variant, ko, proven)}};
}

json to_json(const LemmaConstants& L, double gamma) {
  return {{"norm_A", L.norm_A},
          {"decay_rate", L.decay_rate},
          {"kappa", L.kappa},
          {"kappa_chosen", L.kappa_chosen},
          {"g", L.g},
          {"g_attained", L.g_attained},
          {"t_g", L.t_g},
          {"mu", L.mu},
          {"alpha_star", L.alpha_star},
          {"T", L.T},
          {"log10_epsilon", L.log10_epsilon},
          {"log10_paper_radius", L.log10_epsilon + std::log10(gamma)},
          {"epsilon_tight", L.epsilon_tight},
          {"L_e", L.L_e},
          {"L_edot", L.L_edot},
          {"epsilon_tight_inf", L.epsilon_tight_inf},
          {"L_e_inf", L.L_e_inf},
          {"L_edot_inf", L.L_edot_inf},
          {"units", {{"norm_A", "1/s"}, {"decay_rate", "1/s"}, {"kappa", "1/s"}, {"t_g", "s"}, {"T", "s"},
                     {"L_e", "s"}, {"L_e_inf", "s"}}}};
}

json to_json(const ProposedGains& g, double rho) {
  return {{"kv", vector_json(g.kv)}, {"kp", vector_json(g.kp)}, {"ks", g.ks},       {"ko", g.ko},
          {"gamma", g.gamma},        {"delta", g.delta},        {"rho", rho},
          {"units", {{"kv", "1/s"}, {"kp", "1/s^2"}, {"ks", "1/s"}, {"ko", "rad/s^2"}, {"gamma", "rad/s"},
                     {"delta", "rad/s"}, {"rho", "1/s"}}}};
}

json neighbourhood_json(const Neighbourhood& ball, const Neighbourhood& box) {
  json j = {{"joint_ball", ball.joint_ball}};
  if (ball.joint_ball) j["radius_state"] = finite_json(ball.radius_state);
  else j["radius_e_rad"] = ball.radius_e, j["radius_edot_rad_s"] = ball.radius_edot;
  j["box_e_rad"] = finite_json(box.box_e.maxCoeff());
  j["box_edot_rad_s"] = finite_json(box.box_edot.maxCoeff());
  return j;
}

json to_json(const VariantAnalysis& va, const AnalysisResult& r) {
  // "conditions": from the proven upper bounds when they were computed, else from the sampled
  // lower bounds (marked by "from"); "conditions_sampled" always the latter.
  // Both carry "sampled_pass": the sampled lower bounds' verdict (optimistic).
  json conditions = json::object(), sampled = json::object();
  for (size_t k = 0; k < va.conditions.size(); ++k) {
    const GainCondition& c = r.certify ? va.certified_conditions[k] : va.conditions[k];
    const GainCondition& s = va.conditions[k];
    conditions[c.key] = to_json(c, va.variant, r.gains.ko, r.certify);
    conditions[c.key]["sampled_pass"] = s.certified();
    sampled[s.key] = to_json(s, va.variant, r.gains.ko, false);
    sampled[s.key]["sampled_pass"] = s.certified();
  }
  return {{"neighbourhood", neighbourhood_json(va.ball, va.box)},
          {"bounds",
           {{"N", to_json(va.N, r.uncertainty)}, {"M", to_json(va.M, r.uncertainty)},
            {"N_inf", to_json(va.N_inf, r.uncertainty)}, {"M_inf", to_json(va.M_inf, r.uncertainty)}}},
          {"conditions", conditions},
          {"conditions_sampled", sampled}};
}

json to_json(const TbetaAnalysis& run, const AnalysisResult& r) {
  json variants = json::object();
  for (const VariantAnalysis& va : run.variants) variants[to_string(va.variant)] = to_json(va, r);
  return {{"tbeta_s", run.tbeta}, {"tbeta_ms", 1e3 * run.tbeta}, {"variants", variants}};
}

json to_json(const AnalysisResult& r) {
  json runs = json::array();
  for (const TbetaAnalysis& run : r.runs) runs.push_back(to_json(run, r));
  const CheckOutcome c = check_outcome(r);
  json j = {{"spec", r.spec_path},
          {"gains", to_json(r.gains, r.rho)},
          {"lemma", to_json(r.lemma, r.gains.gamma)},
          {"budget", r.budget},
          {"seed", r.seed},
          {"paper_budget_fraction", AnalysisOptions{}.paper_budget_fraction},
          {"note", r.certify ? "bounds: lower (= value, attained) and upper (proven); conditions from the upper bounds"
                             : "bounds are sampled lower bounds of the true maxima (no upper bounds: nothing certified)"},
          {"certify", r.certify},
          {"tol", r.tol},
          {"certify_seconds", r.certify_seconds},
          {"runs", runs},
          {"check", {{"certified", c.certified && c.proven}, {"certified_by", c.certified_by},
                     {"nearest_fix", c.nearest_fix}, {"sampled_pass", c.sampled_pass}, {"plausible", c.plausible}}}};
  if (r.nominal) j["nominal"] = to_json(*r.nominal);
  return j;
}

namespace {
// One nominal analysis: the lower bounds and, per condition, whether it is empty and the value
// that decides it (docs/json.md, "nominal").
json nominal_run_json(const NominalRun& run) {
  json variants = json::object();
  for (const VariantAnalysis& va : run.analysis.runs.at(0).variants) {
    json conditions = json::object();
    for (int k = 0; k < 4; ++k) {
      const GainCondition& c = va.conditions[k];
      const DecidingValue d = deciding_value(va, c.result, run.analysis.gains, run.analysis.rho);
      conditions[c.key] = {{"label", c.label},     {"empty", !c.feasible},
                           {"empty_because", c.empty_because},
                           {"deciding", {{"name", d.name}, {"value", finite_json(d.value)}}}};
    }
    variants[to_string(va.variant)] = {
        {"bounds", {{"N", finite_json(va.N.value)}, {"M", finite_json(va.M.value)},
                    {"N_inf", finite_json(va.N_inf.value)}, {"M_inf", finite_json(va.M_inf.value)}}},
        {"N_vacuous", va.N.vacuous || va.N_inf.vacuous},
        {"conditions", conditions}};
  }
  return {{"what", run.what},         {"gamma", run.gamma},      {"tbeta_s", run.tbeta},
          {"tbeta_ms", 1e3 * run.tbeta}, {"armature", run.armature}, {"budget", run.analysis.budget},
          {"variants", variants}};
}
}  // namespace

json to_json(const NominalCheck& n) {
  json runs = json::array(), what_if = json::array(), failures = json::array();
  for (const NominalRun& r : n.runs) runs.push_back(nominal_run_json(r));
  for (const NominalRun& r : n.what_if) what_if.push_back(nominal_run_json(r));
  for (const NominalFailure& f : n.failures)
    failures.push_back({{"tbeta_s", f.tbeta}, {"variant", to_string(f.variant)}, {"result", result_info(f.result).key},
                        {"label", result_info(f.result).label}, {"because", f.because}, {"proven", true}});
  return {{"payload_kg", n.payload},
          {"note", "sampled lower bounds at the nominal point (no parameter error, the payload range's lower end), "
                   "a point of the uncertainty set: an empty condition there is empty over the set (proven)"},
          {"none_possible", n.none_possible},
          {"none_possible_tbeta_s", n.none_possible ? json(n.none_possible_tbeta) : json(nullptr)},
          {"failures", failures},
          {"runs", runs},
          {"what_if", what_if}};
}

json to_json(const UrdfBodySource& s) {
  auto v3 = [](const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); };
  const Mat3& I = s.merged_inertia;
  json j = {{"joint", s.joint},
            {"link", s.link},
            {"origin_xyz_m", v3(s.origin_xyz)},
            {"origin_rpy_rad", v3(s.origin_rpy)},
            {"axis", v3(s.axis)},
            {"merged", s.merged},
            {"merged_mass_kg", s.merged_mass},
            {"merged_com_m", v3(s.merged_com)},
            {"merged_inertia_kgm2", {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)}}};
  j["inertial"] = s.has_inertial ? json{{"mass_kg", s.mass},
                                        {"origin_xyz_m", v3(s.com_xyz)},
                                        {"origin_rpy_rad", v3(s.com_rpy)},
                                        {"inertia_kgm2", s.inertia}}
                                 : json(nullptr);
  return j;
}

const std::vector<MetricField>& metric_fields() {
  using M = MetricField;
  static const std::vector<MetricField> fields{
      {"theta_max_deg", "theta_M", "deg", &RunMetrics::theta_max_deg, M::TableII},
      {"theta_rms_deg", "theta_rms", "deg", &RunMetrics::theta_rms_deg, M::TableII},
      {"tau_max_Nm", "tau_M", "N m", &RunMetrics::tau_max_Nm, M::TableII},
      {"tau_rms_Nm", "tau_rms", "N m", &RunMetrics::tau_rms_Nm, M::TableII},
      {"s_max", "max ||s||", "rad/s", &RunMetrics::s_max, M::Extra},
      {"s_max_inf", "max ||s||_inf", "rad/s", &RunMetrics::s_max_inf, M::Extra},
      {"x_err_max", "max ||x - x_d||", "rad, rad/s", &RunMetrics::x_err_max, M::Extra},
      {"tau_variation_Nm", "TV(tau)", "N m", &RunMetrics::tau_variation_Nm, M::Extra},
      {"e_max_inf_rad", "max ||e||_inf", "rad", &RunMetrics::e_max_inf, M::JsonOnly},
      {"edot_max_inf_rad_s", "max ||e'||_inf", "rad/s", &RunMetrics::edot_max_inf, M::JsonOnly}};
  return fields;
}

const MetricField& metric_field(const std::string& key) {
  for (const MetricField& f : metric_fields())
    if (key == f.key) return f;
  throw InputError("metric", "'" + key + "' is not a metric");
}

json to_json(const RunMetrics& m) {
  json j = json::object();
  for (const MetricField& f : metric_fields()) j[f.key] = m.*f.member;
  j["tau_max_per_joint_Nm"] = m.tau_max_per_joint;
  j["samples"] = m.samples;
  j["saturated_fraction_per_joint"] = m.saturated_fraction;
  j["qd_max_per_joint_rad_s"] = m.qd_max_per_joint;
  j["velocity_exceeded_fraction_per_joint"] = m.velocity_exceeded_fraction;
  return j;
}

json to_json(const SimulationCase& c) {
  return {{"controller", c.controller},
          {"payload_kg", c.payload_kg},
          {"tbeta_s", c.tbeta_s ? json(*c.tbeta_s) : json(nullptr)},
          {"tbeta_ms", c.tbeta_s ? json(1e3 * *c.tbeta_s) : json(nullptr)},
          {"interpolate_feedforward", c.interpolate_feedforward}};
}

}  // namespace cdcsynth
