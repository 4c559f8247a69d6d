// The printouts of `analyze` and `check`: text with units, and JSON with every number.
#include <cmath>
#include <complex>
#include <sstream>

#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/schema/encode.hpp"
#include "cdcsynth/report/printouts.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"

namespace cdcsynth {
namespace {

std::string num(double v, int digits = 5) { return format_number(v, digits); }

const char* unit_of(BoundKind k) { return (k == BoundKind::N || k == BoundKind::N_inf) ? " rad/s^2" : ""; }

std::string parameters_text(const UncertaintySet& u, const std::vector<double>& rel) {
  std::ostringstream o;
  for (int k = 0; k < u.size(); ++k)
    o << (k ? ", " : "") << u.parameters[k].name() << " " << (rel[k] >= 0 ? "+" : "") << num(100 * rel[k], 3) << " %";
  return o.str();
}

std::string eigenvalues_text(const LemmaConstants& L) {
  std::ostringstream o;
  for (int i = 0; i < L.kv.size(); ++i) {
    const double kv = L.kv[i], kp = L.kp[i], disc = kv * kv - 4 * kp;
    o << (i ? "; " : "") << "joint " << i + 1 << ": ";
    if (disc > 0) o << num(0.5 * (-kv - std::sqrt(disc))) << ", " << num(0.5 * (-kv + std::sqrt(disc)));
    else if (disc == 0) o << num(-0.5 * kv) << " (double, A defective)";
    else o << num(-0.5 * kv) << " +- " << num(0.5 * std::sqrt(-disc)) << "i";
  }
  return o.str() + " 1/s";
}

void bound_detail(std::ostringstream& o, const AnalysisResult& r, LemmaVariant v, const BoundResult& b) {
  const BoundArgmax& a = b.argmax;
  o << "  " << to_string(v) << " " << to_string(b.kind) << " = " << num(b.value, 6) << unit_of(b.kind)
    << (b.vacuous ? " (vacuous)" : "") << ": t = " << num(a.t, 6) << " s (held sample " << a.sample
    << "), q = " << format_vector(a.q, 4) << " rad, q' = " << format_vector(a.qd, 4) << " rad/s";
  if (b.kind == BoundKind::N || b.kind == BoundKind::N_inf) o << ", s = " << format_vector(a.s, 4) << " rad/s";
  o << ", payload " << num(a.payload, 4) << " kg";
  if (r.uncertainty.size()) o << ", " << parameters_text(r.uncertainty, a.relative);
  o << "\n      " << b.evaluations << " evaluations (" << b.sample_evaluations << " sampled, best sample "
    << num(b.sampled, 6) << "; refined by " << b.refinement << "; final best at evaluation " << b.best_at
    << "); best vs evaluations:";
  for (const ConvergencePoint& c : b.history) o << " " << c.evaluations << ":" << num(c.best, 6);
  o << "\n";
}

}  // namespace

std::string format_analysis(const AnalysisResult& r, const std::string& command) {
  const LemmaConstants& L = r.lemma;
  const ProposedGains& g = r.gains;
  std::ostringstream o;
  o << "cdcsynth " << command << " " << r.spec_path << "\n"
    << "gains: K_v = " << format_vector(g.kv, 4) << " 1/s, K_p = " << format_vector(g.kp, 4)
    << " 1/s^2, k_s = " << num(g.ks) << " 1/s, k_o = " << num(g.ko) << " rad/s^2, gamma = " << num(g.gamma)
    << " rad/s, Delta = " << num(g.delta) << " rad/s, rho = " << num(r.rho) << " 1/s\n"
    << "uncertainty: " << r.uncertainty.size() << " relative parameter errors";
  for (const UncertainParameter& p : r.uncertainty.parameters)
    o << ", " << p.name() << (p.alias().empty() || p.alias() == p.name() ? "" : " (" + p.alias() + ")") << " +-"
      << num(100 * p.bound, 3) << " %";
  o << "; payload " << num(r.uncertainty.payload_min) << " to " << num(r.uncertainty.payload_max)
    << " kg; T_alpha = " << format_duration(r.talpha) << "; budget " << r.budget << " evaluations per bound, seed "
    << r.seed << "\n"
    << "errata applied (notes.md): (34) uses q''bar_d - q''_d; alpha* = mu/(1+mu); (64) uses sum |dD_ij|;\n"
    << "  feedforward held at q_d(k T_beta); Section 4 trajectory = cycloidal with sin/(2 pi)\n\n"
    << "Lemma constants\n"
    << "  A (7): eigenvalues " << eigenvalues_text(L) << "; decay rate " << num(L.decay_rate) << " 1/s; ||A|| (9) = "
    << num(L.norm_A, 6) << " 1/s\n"
    << "  (8): kappa = " << num(L.kappa, 6) << " 1/s (" << (L.kappa_chosen ? "chosen to minimise epsilon" : "given")
    << "), g = " << num(L.g, 7) << " (certified sup_t ||e^{At}|| e^{kappa t}; attained " << num(L.g_attained, 7)
    << " at t = " << num(L.t_g, 4) << " s)\n"
    << "  mu (18) = " << num(L.mu, 6) << ", alpha* = " << num(L.alpha_star, 6) << ", T (19) = " << num(L.T, 5)
    << " s, epsilon (17) = 10^" << num(L.log10_epsilon, 4) << "  (paper: ||x - x_d|| <= 10^"
    << num(L.log10_epsilon + std::log10(g.gamma), 4) << " rad, rad/s: vacuous)\n"
    << "  tight: epsilon_tight = " << num(L.epsilon_tight, 6) << " -> ||x - x_d|| <= " << num(L.epsilon_tight * g.gamma)
    << " (rad, rad/s); per joint inf-norm " << num(L.epsilon_tight_inf, 6) << "\n"
    << "  split: L_e = " << num(L.L_e, 6) << " -> ||e|| <= " << num(L.L_e * g.gamma) << " rad; L_edot = "
    << num(L.L_edot, 6) << " -> ||e'|| <= " << num(L.L_edot * g.gamma) << " rad/s; per joint inf-norm L_e = "
    << num(L.L_e_inf, 6) << ", L_edot = " << num(L.L_edot_inf, 6) << "\n"
    << "  initial state: ||e(t0)|| = " << num(r.start.e.norm()) << " rad, ||e'(t0)|| = " << num(r.start.edot.norm())
    << " rad/s, ||s(t0)|| = " << num(r.start.s.norm()) << " rad/s\n";
  for (const TbetaAnalysis& run : r.runs) {
    o << "\nDisturbance bounds at T_beta = " << format_duration(run.tbeta)
      << ": sampled LOWER bounds of the true maxima (quasi-random sampling + local refinement;\n"
         "  a gain range computed from them alone is optimistic; the proven upper bounds follow unless --no-certify)\n"
      << "  variant   N [rad/s^2]     M [-]        N_inf [rad/s^2]  M_inf [-]\n";
    for (const VariantAnalysis& va : run.variants) {
      auto cell = [&](const BoundResult& b) {
        std::string s = num(b.value, 6) + (b.vacuous ? " (vacuous)" : "");
        s.resize(std::max<size_t>(s.size() + 1, 16), ' ');
        return s;
      };
      std::string name = to_string(va.variant);
      name.resize(10, ' ');
      o << "  " << name << cell(va.N) << cell(va.M) << cell(va.N_inf) << cell(va.M_inf) << "\n";
    }
    if (r.certify) {
      o << "  and proven UPPER bounds beside them (interval branch and bound, tolerance " << num(100 * r.tol, 3)
        << " %: lower <= true maximum <= upper):\n";
      for (const VariantAnalysis& va : run.variants)
        for (const BoundResult* b : {&va.N, &va.M, &va.N_inf, &va.M_inf}) {
          const char* unit = (b->kind == BoundKind::N || b->kind == BoundKind::N_inf) ? " rad/s^2" : "";
          o << "  " << to_string(va.variant) << " " << num(b->value, 6) << " <= " << to_string(b->kind) << " <= "
            << (std::isfinite(b->upper) ? num(b->upper, 6) : std::string("?")) << unit << " (";
          if (std::isfinite(b->upper)) o << "gap " << num(100 * b->gap, 3) << " %, ";
          o << b->boxes << " boxes, " << num(b->certify_seconds, 3) << " s, " << b->certify_status;
          if (!b->certify_note.empty()) o << ": " << b->certify_note;
          o << ")\n";
        }
    } else {
      o << "  no upper bounds were computed (--no-certify): nothing below is certified\n";
    }
    o << "  where each maximum was attained, and how it converged:\n";
    for (const VariantAnalysis& va : run.variants)
      for (const BoundResult* b : {&va.N, &va.M, &va.N_inf, &va.M_inf}) bound_detail(o, r, va.variant, *b);
    if (r.certify) {
      o << "Gain conditions at T_beta = " << format_duration(run.tbeta) << " (k_o = " << num(g.ko)
        << " rad/s^2), CERTIFIED intervals from the upper bounds:\n";
      for (const VariantAnalysis& va : run.variants)
        for (const GainCondition& c : va.certified_conditions) o << "  " << verdict(c, va.variant, g.ko) << "\n";
    }
    o << "Gain conditions at T_beta = " << format_duration(run.tbeta) << " (k_o = " << num(g.ko)
      << " rad/s^2), SAMPLED intervals from the lower bounds (optimistic):\n";
    for (const VariantAnalysis& va : run.variants)
      for (const GainCondition& c : va.conditions) o << "  " << verdict(c, va.variant, g.ko, false) << "\n";
  }
  o << "\n(sampled bounds computed in " << num(r.seconds, 3) << " s";
  if (r.certify) o << ", upper bounds in " << num(r.certify_seconds, 3) << " s";
  o << ")\n";
  if (r.nominal) o << format_nominal(*r.nominal);
  return o.str();
}

namespace {

// One bound as "lower/upper" (upper "none" when none was proven, omitted with --no-certify).
std::string bound_cell(const BoundResult& b, bool certify) {
  if (b.vacuous) return "vacuous";
  std::string s = num(b.value, 4);
  if (certify) s += "/" + (std::isfinite(b.upper) ? num(b.upper, 4) : std::string("none"));
  return s;
}

std::string padded(std::string s, size_t width) {
  s.resize(std::max(s.size() + 1, width), ' ');
  return s;
}

// A result's verdict in one word: CERT (holds with the proven upper bounds), sampled (holds
// with the sampled lower bounds only), no.
std::string result_word(const VariantAnalysis& va, size_t k, bool certify) {
  if (certify && va.certified_conditions[k].certified()) return "CERT";
  return va.conditions[k].certified() ? "sampled" : "no";
}

}  // namespace

std::string format_analysis_summary(const AnalysisResult& r, const std::string& command) {
  const ProposedGains& g = r.gains;
  std::ostringstream o;
  o << "cdcsynth " << command << " " << r.spec_path << " (summary; without --summary: every number and where it was attained)\n"
    << "gains: k_o = " << num(g.ko) << " rad/s^2, k_s = " << num(g.ks) << " 1/s, gamma = " << num(g.gamma)
    << " rad/s, Delta = " << num(g.delta) << " rad/s; payload " << num(r.uncertainty.payload_min) << " to "
    << num(r.uncertainty.payload_max) << " kg, " << r.uncertainty.size() << " parameter errors\n";
  for (const TbetaAnalysis& run : r.runs) {
    o << padded("T_beta = " + format_duration(run.tbeta), 16) << padded("N [rad/s^2]", 17) << padded("M", 15)
      << padded("N_inf [rad/s^2]", 17) << padded("M_inf", 15) << "Th1 / Cor1 / Th2 / Cor2\n";
    for (const VariantAnalysis& va : run.variants) {
      o << "  " << padded(to_string(va.variant), 14) << padded(bound_cell(va.N, r.certify), 17)
        << padded(bound_cell(va.M, r.certify), 15) << padded(bound_cell(va.N_inf, r.certify), 17)
        << padded(bound_cell(va.M_inf, r.certify), 15);
      for (size_t k = 0; k < va.conditions.size(); ++k) o << (k ? " / " : "") << result_word(va, k, r.certify);
      o << "\n";
    }
  }
  o << (r.certify ? "bounds: sampled lower/proven upper; " : "bounds: sampled lower (--no-certify: no upper bounds); ")
    << "CERT = holds with the upper bounds, sampled = only with the lower ones\n";
  const CheckOutcome c = check_outcome(r);
  if (c.certified && c.proven) {
    o << "CERTIFIED by";
    for (size_t i = 0; i < c.certified_by.size(); ++i) o << (i ? "; " : " ") << c.certified_by[i];
    o << "\n";
  } else {
    o << "NOT CERTIFIED." << (c.plausible.empty() ? "" : " " + c.plausible + ".") << "\nNearest fix: " << c.nearest_fix
      << "\n";
  }
  if (r.nominal) o << format_nominal_summary(*r.nominal);
  return o.str();
}

std::string analysis_json(const AnalysisResult& r) {
  nlohmann::json j = to_json(r);
  if (!r.runs.empty()) {  // the first T_beta also at the top level, as `analyze` first offered it
    const nlohmann::json& first = j["runs"][0];
    j["tbeta_s"] = first["tbeta_s"];
    for (const auto& [v, va] : first["variants"].items()) {
      j["bounds"][v] = va["bounds"];
      j["conditions"][v] = va["conditions"];
    }
  }
  j["certified"] = j["check"]["certified"];
  j["certified_by"] = j["check"]["certified_by"];
  j["nearest_fix"] = j["check"]["nearest_fix"];
  if (!r.runs.empty())
    for (const auto& [v, va] : j["runs"][0]["variants"].items()) j["conditions_sampled"][v] = va["conditions_sampled"];
  return j.dump(2) + "\n";
}

namespace {

// "split Corollary 1 (48)": a failure's name.
std::string failure_name(const NominalFailure& f) {
  return std::string(result_info(f.result).label) + ", " + to_string(f.variant);
}

const VariantAnalysis* variant_of(const NominalRun& run, LemmaVariant v) {
  for (const VariantAnalysis& va : run.analysis.runs.at(0).variants)
    if (va.variant == v) return &va;
  return nullptr;
}

}  // namespace

std::string format_nominal_summary(const NominalCheck& n) {
  std::ostringstream o;
  o << "nominal point (no parameter error, payload " << num(n.payload) << " kg): ";
  if (n.failures.empty()) {
    o << "no interval is empty there (the uncertainty, or k_o, k_s, is what fails)\n";
    return o.str();
  }
  o << "PROVEN impossible:";
  size_t shown = 0;
  for (const NominalFailure& f : n.failures) {
    if (result_info(f.result).theorem && !variant_info(f.variant).rigorous) continue;  // N vacuous there
    if (shown++ < 6) o << (shown > 1 ? ";" : "") << " " << failure_name(f) << " at T_beta = " << format_duration(f.tbeta);
  }
  if (shown > 6) o << "; and " << shown - 6 << " more";
  if (shown == 0) o << " the paper variant's theorems only (N vacuous)";
  o << "\n";
  if (n.none_possible)
    o << "  no result of any analysed variant can hold at T_beta = " << format_duration(n.none_possible_tbeta)
      << ": no k_o, k_s certifies these K_v, K_p at this gamma (without --summary: what would change it)\n";
  return o.str();
}

std::string format_nominal(const NominalCheck& n) {
  std::ostringstream o;
  if (n.runs.empty()) return "";
  const AnalysisResult& first = n.runs.front().analysis;
  o << "\nAt the nominal point (no parameter error, payload " << num(n.payload) << " kg; the same gains, gamma = "
    << num(first.gains.gamma) << " rad/s and lemma variants; sampled LOWER bounds, " << first.budget
    << " evaluations per bound):\n";
  for (const NominalRun& run : n.runs) {
    o << "  " << padded("T_beta = " + format_duration(run.tbeta), 16) << padded("N [rad/s^2]", 14) << padded("M", 11)
      << padded("N_inf [rad/s^2]", 17) << padded("M_inf", 11) << "Th1 / Cor1 / Th2 / Cor2 (empty = proven impossible)\n";
    for (const VariantAnalysis& va : run.analysis.runs.at(0).variants) {
      o << "    " << padded(to_string(va.variant), 14) << padded(bound_cell(va.N, false), 14)
        << padded(bound_cell(va.M, false), 11) << padded(bound_cell(va.N_inf, false), 17)
        << padded(bound_cell(va.M_inf, false), 11);
      for (size_t k = 0; k < 4; ++k) o << (k ? " / " : "") << (va.conditions[k].feasible ? "open" : "EMPTY");
      o << "\n";
    }
  }
  if (n.failures.empty()) {
    o << "  no interval is empty at the nominal point: the uncertainty set (or k_o, k_s) is what fails, not the\n"
         "  nominal robot at this gamma and T_beta (a lower bound below the limit proves nothing either way)\n";
    return o.str();
  }
  o << "  PROVEN impossible (the nominal point lies in the uncertainty set and a sampled value is attained\n"
       "  there, so the maximum over the set is at least as large; a larger N or M never opens an interval):\n";
  for (const NominalFailure& f : n.failures)
    o << "    T_beta = " << format_duration(f.tbeta) << ": " << failure_name(f) << " holds for no k_o"
      << (result_info(f.result).theorem ? " at this k_s" : " and no k_s") << ": " << f.because << "\n";
  if (n.none_possible)
    o << "  => at T_beta = " << format_duration(n.none_possible_tbeta)
      << " no result of any analysed variant can hold: no k_o, k_s certifies this robot with K_v = "
      << format_vector(first.gains.kv, 4) << " 1/s, K_p = " << format_vector(first.gains.kp, 4)
      << " 1/s^2 at gamma = " << num(first.gains.gamma) << " rad/s.\n";
  if (n.what_if.empty()) return o.str();
  o << "  What would change it: the deciding nominal value (>= 1: empty) of each failure at T_beta = "
    << format_duration(n.failures.front().tbeta) << " (lower bounds again:\n"
       "  below 1 it is no longer ruled out, which does not make it hold)\n";
  const NominalRun* base = nullptr;
  for (const NominalRun& r : n.runs)
    if (r.tbeta == n.failures.front().tbeta) base = &r;
  for (const NominalFailure& f : n.failures) {
    if (f.tbeta != n.failures.front().tbeta || !base || !variant_info(f.variant).rigorous) continue;
    const VariantAnalysis* va = variant_of(*base, f.variant);
    const DecidingValue d = deciding_value(*va, f.result, base->analysis.gains, base->analysis.rho);
    o << "    " << failure_name(f) << ": " << d.name << " = " << num(d.value, 4) << " as analysed";
    for (const NominalRun& w : n.what_if) {
      const VariantAnalysis* wa = variant_of(w, f.variant);
      if (!wa) continue;
      o << "; " << num(deciding_value(*wa, f.result, w.analysis.gains, w.analysis.rho).value, 4) << " " << w.what;
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace cdcsynth
