// The synthesis' printouts: a plain summary (stdout), a Markdown report and JSON.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/schema/encode.hpp"
#include "cdcsynth/report/printouts.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"

namespace cdcsynth {
namespace {

std::string num(double v, int digits = 5) { return format_number(v, digits); }

// The worst simulated values over every corner run of one T_beta (tbeta < 0: all).
struct CornerExtremes {
  int runs = 0, diverged = 0;
  double s = 0, s_inf = 0, x_err = 0, e_inf = 0, variation = 0;
  std::vector<double> tau;
};

CornerExtremes worst_of(const SynthesisResult& r, double tbeta) {
  CornerExtremes w;
  for (const CornerRun& c : r.corners) {
    if (tbeta >= 0 && std::fabs(c.tbeta - tbeta) > 1e-12) continue;
    ++w.runs;
    if (c.diverged) { ++w.diverged; continue; }
    const RunMetrics& m = c.metrics;
    w.s = std::max(w.s, m.s_max), w.s_inf = std::max(w.s_inf, m.s_max_inf);
    w.x_err = std::max(w.x_err, m.x_err_max), w.e_inf = std::max(w.e_inf, m.e_max_inf);
    w.variation = std::max(w.variation, m.tau_variation_Nm);
    const std::vector<double>& tau = m.tau_max_per_joint;
    if (w.tau.size() < tau.size()) w.tau.resize(tau.size(), 0.0);
    for (size_t i = 0; i < tau.size(); ++i) w.tau[i] = std::max(w.tau[i], tau[i]);
  }
  return w;
}

std::string list(const std::vector<double>& v, int digits = 4) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i], digits);
  return s + "]";
}

std::string gains_line(const ProposedGains& g) {
  return "K_v = " + format_vector(g.kv, 5) + " 1/s, K_p = " + format_vector(g.kp, 5) + " 1/s^2, k_s = " + num(g.ks) +
         " 1/s, k_o = " + num(g.ko) + " rad/s^2, gamma = " + num(g.gamma) + " rad/s, Delta = " + num(g.delta) + " rad/s";
}

std::string varied(const SynthesisOptions& o) {
  std::string s;
  for (int i = 0; i < kGainCount; ++i)
    if (o.vary[i]) s += (s.empty() ? "" : ",") + std::string(to_string(static_cast<Gain>(i)));
  return s;
}

std::vector<double> tbetas(const SynthesisResult& r) {
  std::vector<double> t;
  for (const TbetaAnalysis& run : r.verification.runs) t.push_back(run.tbeta);
  return t;
}

const GainCondition* condition(const SynthesisResult& r, size_t run) {
  if (!r.result) return nullptr;
  const size_t i = static_cast<size_t>(*r.result);  // the order of VariantAnalysis::conditions
  const VariantAnalysis& v = r.verification.runs[run].variants.front();
  return r.verification.certify ? &v.certified_conditions[i] : &v.conditions[i];  // upper bounds when proven
}

std::vector<double> limits(const SynthesisResult& r, size_t n) {
  std::vector<double> l = r.torque_limits;
  l.resize(n, INFINITY);
  return l;
}

}  // namespace

std::string format_synthesis(const SynthesisResult& r) {
  const SynthesisOptions& o = r.options;
  std::ostringstream out;
  out << "cdcsynth synth " << r.spec_path << ": objective " << to_string(o.objective) << ", lemma "
      << to_string(o.variant) << ", varying " << varied(o) << ", margin (k_s + k_o/Delta) T_alpha <= " << num(o.margin)
      << ", k_o = " << num(o.ko_factor) << " x its lower side\n";
  out << "search: " << r.candidates << " candidates (Halton design + NLopt COBYLA, " << r.search_rounds
      << " round(s)), bounds at " << o.search_budget << " evaluations each (" << r.bound_evaluations
      << " in all), " << num(r.seconds_search, 3) << " s; verification " << num(r.seconds_verify, 3)
      << " s; corner simulations " << num(r.seconds_simulate, 3) << " s\n";
  if (r.inflation_N != 1 || r.inflation_M != 1)
    out << "  the search's bounds were scaled by N x " << num(r.inflation_N, 4) << ", M x " << num(r.inflation_M, 4)
        << " to match the full budget's\n";
  if (!r.feasible) {
    out << "\nNO GAIN SET in the allowed ranges is both certified and implementable.\n"
        << "  blocking: " << r.blocking << "\n"
        << "  least-violating candidate: " << gains_line(r.gains) << (r.result_key().empty() ? "" : ", " + r.result_key()) << "\n";
    if (!r.N.empty())
      out << (r.bounds_verified ? "  its proven upper bounds (full budget; inf: none proven): N = "
                                : "  its sampled bounds (search budget): N = ")
          << list(r.N) << ", M = " << list(r.M) << "\n";
    if (r.nominal) out << format_nominal(*r.nominal);
    return out.str();
  }
  if (r.certified)
    out << "\nSYNTHESIZED, CERTIFIED by " << r.result_label() << " (" << to_string(o.variant)
        << ") at every T_beta with proven UPPER bounds of the disturbance bounds (k_o chosen from them):\n  "
        << gains_line(r.gains) << "\n";
  else
    out << "\nSYNTHESIZED with sampled LOWER bounds only (--no-certify): NOT certified; " << r.result_label() << " ("
        << to_string(o.variant) << ") holds with the sampled bounds at every T_beta:\n  " << gains_line(r.gains) << "\n";
  out << "  objective (" << to_string(o.objective) << "): " << num(r.objective) << " " << r.objective_unit << "\n";
  for (size_t j = 0; j < r.verification.runs.size(); ++j) {
    const GainCondition* c = condition(r, j);
    out << "  T_beta = " << format_duration(r.verification.runs[j].tbeta) << (r.verification.certify ? ": N <= " : ": N = ") << num(r.N[j])
        << (r.verification.certify ? ", M <= " : ", M = ") << num(r.M[j])
        << "; " << verdict(*c, o.variant, r.gains.ko) << "\n";
  }
  out << "  sampled-data margin (k_s + k_o/Delta) T_alpha = " << num(r.choice.margin_value, 6) << " <= " << num(o.margin) << "\n";
  out << "  guaranteed while ||s|| <= gamma: ||x - x_d|| <= " << num(r.bound.state) << " (rad, rad/s), ||e|| <= "
      << num(r.bound.position) << " rad\n";
  if (!r.torque_checked) {
    out << "  torque limits NOT checked (--no-simulation)\n";
    return out.str();
  }
  // The controller the result certifies (Theorem 1's when there is none: not reached, feasible).
  const ControllerInfo& controller = controller_info(result_info(r.result.value_or(Result::Theorem1)).controller);
  const std::string ctrl = controller.name;
  const bool inf = controller.infinity_norm;
  for (double tb : tbetas(r)) {
    const CornerExtremes w = worst_of(r, tb);
    out << "  simulation (" << ctrl << ", T_beta = " << format_duration(tb) << ", " << w.runs << " corner runs"
        << (w.diverged ? ", " + std::to_string(w.diverged) + " DIVERGED" : "") << "): max " << (inf ? "||s||_inf" : "||s||")
        << " = " << num(inf ? w.s_inf : w.s, 4) << " rad/s (gamma " << num(r.gains.gamma, 4) << "), max ||x - x_d|| = "
        << num(w.x_err, 4) << " (bound " << num(r.bound.state, 4) << "), peak |tau_i| = " << list(w.tau) << " N m (limits "
        << list(limits(r, w.tau.size())) << ")\n";
  }
  out << "  within the guaranteed bound and the torque limits: " << (r.torque_ok ? "yes" : "NO") << "\n";
  return out.str();
}

std::string synthesis_markdown(const SynthesisResult& r, const std::string& command_line) {
  const SynthesisOptions& o = r.options;
  std::ostringstream md;
  md << "# Gain synthesis: " << r.spec_path << "\n\n`" << command_line << "`\n\n";
  md << "| setting | value |\n|---|---|\n| objective | " << to_string(o.objective) << " |\n| lemma variant | "
     << to_string(o.variant) << " |\n| varied gains | " << varied(o) << " |\n| margin | (k_s + k_o/Δ)·T_α ≤ " << num(o.margin)
     << " |\n| k_o | " << num(o.ko_factor) << " × its sampled lower side |\n| search | " << r.candidates
     << " candidates, " << o.search_budget << " evaluations per bound, " << num(r.seconds_search, 3)
     << " s |\n| verification | full budget, " << num(r.seconds_verify, 3) << " s; simulations " << num(r.seconds_simulate, 3)
     << " s |\n\n";
  if (!r.feasible) {
    md << "## Result: no certified and implementable gain set\n\n**Blocking:** " << r.blocking
       << "\n\nLeast-violating candidate: " << gains_line(r.gains) << (r.result_key().empty() ? "" : " (" + r.result_key() + ")") << ".\n";
    if (!r.N.empty())
      md << (r.bounds_verified ? "Its proven upper bounds at the full budget (∞: none proven): N = "
                               : "Its sampled bounds at the search budget: N = ")
         << list(r.N) << " rad/s², M = " << list(r.M) << ".\n";
    if (r.nominal) md << "\n## Why: the bounds at the nominal point\n\n```" << format_nominal(*r.nominal) << "```\n";
    return md.str();
  }
  const ProposedGains& g = r.gains;
  md << "## Result: " << (r.certified ? "certified (proven upper bounds) by " : "NOT certified (sampled bounds only, --no-certify): ") << r.result_label() << " (" << to_string(o.variant) << ")\n\n"
     << "| K_v [1/s] | K_p [1/s²] | k_s [1/s] | k_o [rad/s²] | γ [rad/s] | Δ [rad/s] | objective |\n|---|---|---|---|---|---|---|\n| "
     << format_vector(g.kv, 5) << " | " << format_vector(g.kp, 5) << " | " << num(g.ks) << " | " << num(g.ko) << " | "
     << num(g.gamma) << " | " << num(g.delta) << " | " << num(r.objective) << " " << r.objective_unit << " |\n\n";
  md << (r.verification.certify ? "| T_β | N ≤ [rad/s²] | M ≤ | k_o interval [rad/s²] | verdict |\n"
                                  : "| T_β | N [rad/s²] | M | k_o interval [rad/s²] | verdict |\n")
     << "|---|---|---|---|---|\n";
  for (size_t j = 0; j < r.verification.runs.size(); ++j) {
    const GainCondition* c = condition(r, j);
    md << "| " << format_duration(r.verification.runs[j].tbeta) << " | " << num(r.N[j]) << " | " << num(r.M[j]) << " | ("
       << num(c->lower) << ", " << (c->upper ? num(*c->upper) : "∞") << ") | " << (c->certified() ? "certified" : "NOT certified")
       << " |\n";
  }
  md << "\nSampled-data margin (k_s + k_o/Δ)·T_α = " << num(r.choice.margin_value, 6) << ". Guaranteed while ‖s‖ ≤ γ: ‖x − x_d‖ ≤ "
     << num(r.bound.state) << " (rad, rad/s), ‖e‖ ≤ " << num(r.bound.position)
     << " rad. "
     << (r.verification.certify ? "N, M are proven upper bounds of the true maxima (interval branch and bound, docs/analysis.md §4a).\n\n"
                                : "N, M are sampled lower bounds of the true maxima (--no-certify: nothing is certified).\n\n");
  if (r.torque_checked) {
    md << "| T_β | corner runs | max ‖s‖ (‖s‖∞) [rad/s] | max ‖x − x_d‖ | max ‖e‖∞ [rad] | peak abs(τ_i) [N m] | limits [N m] |\n"
          "|---|---|---|---|---|---|---|\n";
    for (double tb : tbetas(r)) {
      const CornerExtremes w = worst_of(r, tb);
      md << "| " << format_duration(tb) << " | " << w.runs << (w.diverged ? " (" + std::to_string(w.diverged) + " diverged)" : "")
         << " | " << num(w.s, 4) << " (" << num(w.s_inf, 4) << ") | " << num(w.x_err, 4) << " | " << num(w.e_inf, 4) << " | "
         << list(w.tau) << " | " << list(limits(r, w.tau.size())) << " |\n";
    }
    md << "\nWithin the guaranteed bound and the torque limits: **" << (r.torque_ok ? "yes" : "no") << "**.\n";
  }
  return md.str();
}

std::string synthesis_json(const SynthesisResult& r) {
  using nlohmann::json;
  const SynthesisOptions& o = r.options;
  auto vec = [](const VecN& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  json j;
  j["spec"] = r.spec_path;
  j["feasible"] = r.feasible;
  j["certified"] = r.certified;
  j["objective"] = {{"name", to_string(o.objective)}, {"value", r.objective}, {"unit", r.objective_unit}};
  j["lemma"] = to_string(o.variant);
  j["result"] = r.result_key();
  j["gains"] = {{"kv", vec(r.gains.kv)}, {"kp", vec(r.gains.kp)}, {"ks", r.gains.ks},
                {"ko", r.gains.ko}, {"gamma", r.gains.gamma}, {"delta", r.gains.delta}};
  j["margin"] = {{"limit", o.margin}, {"value", r.choice.margin_value}, {"least_reachable", r.choice.margin_needed}};
  j["ko_factor"] = o.ko_factor;
  j["blocking"] = r.blocking.empty() ? json() : json(r.blocking);
  j["guaranteed"] = {{"state", r.bound.state}, {"position", r.bound.position}, {"s", r.gains.gamma}};
  json runs = json::array();
  for (size_t k = 0; k < r.verification.runs.size(); ++k) {
    const GainCondition* c = condition(r, k);
    json run = {{"tbeta", r.verification.runs[k].tbeta}, {"N", r.N[k]}, {"M", r.M[k]}};
    if (c) run["ko_interval"] = {{"lower", c->lower}, {"upper", c->upper ? json(*c->upper) : json()}, {"certified", c->certified()}};
    runs.push_back(run);
  }
  j["runs"] = runs;
  json corners = json::array();
  for (const CornerRun& c : r.corners)
    corners.push_back({{"corner", c.corner}, {"payload", c.point.payload}, {"tbeta", c.tbeta}, {"diverged", c.diverged},
                       {"tau_peak", c.metrics.tau_max_per_joint}, {"s_max", c.metrics.s_max},
                       {"s_max_inf", c.metrics.s_max_inf}, {"x_err_max", c.metrics.x_err_max},
                       {"e_max_inf", c.metrics.e_max_inf}, {"tau_variation", c.metrics.tau_variation_Nm}});
  j["simulation"] = {{"checked", r.torque_checked}, {"within_limits", r.torque_ok}, {"torque_limits", r.torque_limits}, {"corners", corners}};
  j["search"] = {{"candidates", r.candidates}, {"rounds", r.search_rounds}, {"budget", o.search_budget},
                 {"bound_evaluations", r.bound_evaluations}, {"inflation_N", r.inflation_N}, {"inflation_M", r.inflation_M},
                 {"seconds", r.seconds_search}, {"seconds_verify", r.seconds_verify}, {"seconds_simulate", r.seconds_simulate}};
  json limits = json::array();
  for (double l : r.torque_limits) limits.push_back(std::isfinite(l) ? json(l) : json());
  j["simulation"]["torque_limits"] = limits;
  j["nominal"] = r.nominal ? to_json(*r.nominal) : json();
  return j.dump(2) + "\n";
}

}  // namespace cdcsynth
