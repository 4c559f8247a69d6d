// report.md, rendered from report.json's text alone: every number printed here is a value
// of that JSON (tests/report_test.cpp checks it), formatted by report_number().
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/analysis/conditions.hpp"
#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/report/report.hpp"
#include "report_internal.hpp"

namespace cdcsynth {

std::string report_number(double v) {
  if (!std::isfinite(v)) return v > 0 ? "∞" : v < 0 ? "-∞" : "NaN";
  char buf[40];
  if (v == std::floor(v) && std::fabs(v) < 1e9) std::snprintf(buf, sizeof buf, "%.0f", v);
  else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string report_value(const nlohmann::json& v, const char* null_text) {
  return v.is_number() ? report_number(v.get<double>()) : null_text;
}

std::string report_list(const nlohmann::json& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + report_value(v[i]);
  return out + "]";
}

void report_figure(std::ostringstream& o, const nlohmann::json& plots, const std::string& section,
                   const nlohmann::json* tbeta) {
  for (const nlohmann::json& p : plots)
    if (p.at("section") == section && (!tbeta || (p.contains("tbeta_s") && p.at("tbeta_s") == *tbeta)))
      o << "![" << p.at("caption").get<std::string>() << "](" << p.at("file").get<std::string>() << ")\n\n*"
        << p.at("caption").get<std::string>() << ".*\n\n";
}

namespace {

using nlohmann::json;

std::string num(const json& v, const char* null_text = "—") { return report_value(v, null_text); }

std::string list(const json& v) { return report_list(v); }

void row(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_row(o, cells); }
void table_head(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_table_head(o, cells); }

void header(std::ostringstream& o, const json& j) {
  const json& m = j.at("meta");
  o << "# cdcsynth report: " << m.at("spec_name").get<std::string>() << "\n\n"
    << "| reproducibility | |\n|---|---|\n"
    << "| tool | " << m.at("tool").get<std::string>() << " " << m.at("version").get<std::string>() << " |\n"
    << "| spec | `" << m.at("spec_path").get<std::string>() << "` |\n"
    << "| spec SHA-256 | `" << m.at("spec_sha256").get<std::string>() << "` |\n"
    << "| seed | " << num(m.at("seed")) << " |\n"
    << "| budget | " << num(m.at("budget")) << " evaluations per bound (paper variant: "
    << num(j.at("analysis").at("paper_budget_fraction")) << " of it) |\n"
    << "| command | `" << m.at("command_line").get<std::string>() << "` |\n"
    << "| date (UTC) | " << m.at("date_utc").get<std::string>() << " |\n\n"
    << "Every number below is read from `report.json` beside this file, which `cdcsynth report` wrote in the "
       "same run; `docs/report.md` explains each one.\n\n";
}

// Why it is not certified, from analysis.nominal (docs/analysis.md section 6): the (result,
// variant) already empty at the nominal point, and the deciding value under each change.
void nominal_bullets(std::ostringstream& o, const json& a) {
  if (!a.contains("nominal")) return;
  const json& n = a.at("nominal");
  const json& failures = n.at("failures");
  o << "- **At the nominal point** (no parameter error, payload " << num(n.at("payload_kg")) << " kg; sampled lower "
       "bounds, " << num(n.at("runs")[0].at("budget")) << " evaluations per bound): ";
  if (failures.empty()) {
    o << "no gain condition is empty there, so the uncertainty set (or k_o, k_s) is what fails.\n";
    return;
  }
  o << "**proven impossible** (the nominal point is in the uncertainty set, a sampled value is attained there, and "
       "a larger N or M never opens an interval):\n";
  for (const json& f : failures)
    o << "  - T_β = " << num(1e3 * f.at("tbeta_s").get<double>()) << " ms: " << f.at("label").get<std::string>() << " ("
      << f.at("variant").get<std::string>() << "): " << f.at("because").get<std::string>() << "\n";
  if (n.at("none_possible").get<bool>())
    o << "  - At T_β = " << num(1e3 * n.at("none_possible_tbeta_s").get<double>())
      << " ms no result of any analysed variant can hold: no k_o, k_s certifies these K_v, K_p at this γ.\n";
  const json& what_if = n.at("what_if");
  if (what_if.empty()) return;
  o << "  - What would change it (the deciding nominal value, ≥ 1: empty; a lower bound, so below 1 only means not "
       "ruled out):\n\n    | result | value | as analysed |";
  for (const json& w : what_if) o << " " << w.at("what").get<std::string>() << " |";
  o << "\n    |---|---|---|";
  for (size_t k = 0; k < what_if.size(); ++k) o << "---|";
  o << "\n";
  const double tb = failures[0].at("tbeta_s");
  for (const json& run : n.at("runs")) {
    if (run.at("tbeta_s").get<double>() != tb) continue;
    for (const json& f : failures) {
      if (f.at("tbeta_s").get<double>() != tb || !variant_info(f.at("variant").get<std::string>()).rigorous) continue;
      const std::string v = f.at("variant"), key = f.at("result");
      const json& d = run.at("variants").at(v).at("conditions").at(key).at("deciding");
      o << "    | " << f.at("label").get<std::string>() << ", " << v << " | " << d.at("name").get<std::string>() << " | "
        << num(d.at("value")) << " |";
      for (const json& w : what_if)
        o << " " << (w.at("variants").contains(v) ? num(w.at("variants").at(v).at("conditions").at(key).at("deciding").at("value")) : std::string("—")) << " |";
      o << "\n";
    }
  }
  o << "\n";
}

// "T_β = 10 ms: Corollary 1 (48), split" for every condition whose `key` is true in `which`
// ("conditions": from the upper bounds; "conditions_sampled": from the lower ones).
std::vector<std::string> passing(const json& a, const char* which, const char* key) {
  std::vector<std::string> out;
  for (const json& run : a.at("runs"))
    for (const auto& [v, va] : run.at("variants").items())
      for (const auto& [c, k] : va.at(which).items())
        if (k.at(key).get<bool>())
          out.push_back("T_β = " + num(run.at("tbeta_ms")) + " ms: " + k.at("label").get<std::string>() + ", " + v);
  return out;
}

void conclusion(std::ostringstream& o, const json& j) {
  const json& a = j.at("analysis");
  const json& check = a.at("check");
  const double ko = j.at("gains").at("ko"), gamma = j.at("gains").at("gamma");
  const bool proven = a.at("certify").get<bool>();
  o << "## Conclusion\n\n";
  if (!proven) {
    o << "- **Nothing is certified:** this report computed no upper bounds (`--no-certify`), so no verdict below is "
         "a guarantee.\n";
  } else if (check.at("certified").get<bool>()) {
    o << "- **Certified** (with proven upper bounds of N, M, N∞, M∞; branch and bound to a relative gap of "
      << num(a.at("tol")) << "): the spec's gains (k_o = " << num(ko)
      << " rad/s²) satisfy a gain condition at every analysed T_β:\n";
    for (const json& c : check.at("certified_by")) o << "  - " << c.get<std::string>() << "\n";
  } else {
    o << "- **Not certified** (with proven upper bounds of N, M, N∞, M∞): no gain condition holds for the spec's k_o = "
      << num(ko) << " rad/s² at every analysed T_β. Nearest fix: " << check.at("nearest_fix").get<std::string>() << ".\n";
    if (!check.at("certified_by").empty()) {
      o << "  Conditions certified at some T_β:\n";
      for (const json& c : check.at("certified_by")) o << "  - " << c.get<std::string>() << "\n";
    }
  }
  // What the sampled lower bounds would allow (optimistic), separately.
  const std::vector<std::string> sampled = passing(a, "conditions_sampled", "sampled_pass");
  o << "- **What the sampled bounds would allow** (optimistic: the sampled maxima are lower bounds of the true ones, "
       "so this is no guarantee): "
    << (check.at("sampled_pass").get<bool>() ? "the spec's gains pass at every analysed T_β"
                                             : "the spec's gains do not pass at every analysed T_β")
    << (check.at("plausible").get<std::string>().empty() ? "" : " (" + check.at("plausible").get<std::string>() + ")")
    << (sampled.empty() ? "; no condition passes with them.\n" : "; conditions that pass with them:\n");
  for (const std::string& s : sampled) o << "  - " << s << "\n";
  nominal_bullets(o, j.at("analysis"));
  o << "- **What 'certified' rests on:** "
    << (proven ? "each of N, M, N∞, M∞ has an attained lower bound (sampling and local search) and a proven upper "
                 "bound (interval branch and bound over the same set, `docs/analysis.md` §4a); the certified k_o "
                 "intervals use the upper bounds. The bounds table below gives lower, upper, gap and status, and the "
                 "per-cell figure where each bound is decided.\n"
               : "N, M, N∞, M∞ are maxima found by sampling and local search, lower bounds of the true suprema; "
                 "the k_o intervals computed from them are optimistic.\n")
    << "- **The paper's Lemma 2 is vacuous here:** ε of (17) is 10^" << num(j.at("analysis").at("lemma").at("log10_epsilon"))
    << ", so its neighbourhood has radius 10^" << num(j.at("analysis").at("lemma").at("log10_paper_radius"))
    << " and contains every configuration; the `tight` (ε_tight = " << num(j.at("analysis").at("lemma").at("epsilon_tight"))
    << ") and `split` (L_e = " << num(j.at("analysis").at("lemma").at("L_e")) << ", L_ė = " << num(j.at("analysis").at("lemma").at("L_edot"))
    << ") variants are the rigorous replacements (notes.md).\n";
  std::string over;
  for (const json& r : j.at("simulation").at("runs")) {
    if (!r.contains("within_gamma") || r.at("within_gamma").get<bool>()) continue;
    const json& m = r.at("metrics");
    over += std::string(over.empty() ? "" : "; ") + r.at("controller").get<std::string>() + " at T_β = " +
            num(r.at("tbeta_ms")) + " ms, " + num(r.at("payload_kg")) + " kg: " +
            (m.is_null() ? "diverged" : num(m.at(r.at("s_claim").get<std::string>())) + " rad/s");
  }
  o << "- **What only simulation supports:** on the spec's true plant, the proposed controllers keep the theorem's "
       "‖s‖ within γ = " << num(gamma) << " rad/s in " << num(j.at("simulation").at("proposed_runs_within_gamma")) << " of "
    << num(j.at("simulation").at("proposed_runs")) << " runs"
    << (over.empty() ? "" : " (above γ: " + over + ")") << ". A simulation shows one plant and one trajectory; it "
       "certifies nothing about the rest of the uncertainty set.\n"
    << "- **Sampling:** " << j.at("simulation").at("sampling_flag").at("message").get<std::string>() << "\n";
  if (j.contains("sweep")) {
    const json& sw = j.at("sweep");
    auto up_to = [&](const char* key) {
      std::string any;
      for (const json& r : sw.at(key))
        if (r.at("up_to_ms").is_number())
          any += std::string(any.empty() ? "" : ", ") + r.at("condition").get<std::string>() + " (" +
                 r.at("variant").get<std::string>() + ") up to " + num(r.at("up_to_ms")) + " ms";
      return any;
    };
    const std::string certified = up_to("largest_certified_ms"), sampled_up_to = up_to("largest_sampled_optimistic_ms");
    o << "- **T_β sweep** (" << num(sw.at("points")) << " points, " << num(sw.at("tbeta_ms").front()) << " to "
      << num(sw.at("tbeta_ms").back()) << " ms): "
      << (!sw.at("certify").get<bool>() ? "no upper bounds computed (`--no-certify`), nothing certified"
          : certified.empty()           ? "no result certifies the spec's k_o at any swept T_β"
                                        : "certified " + certified)
      << "; with the sampled bounds (optimistic) "
      << (sampled_up_to.empty() ? "none passes at any swept T_β" : sampled_up_to) << ".\n";
  }
  o << "\n";
}

// A JSON number as the file wrote it: the shortest decimal that reads back to the same double
// (nlohmann's dump), so that a user can compare it with the URDF digit for digit.
std::string exact(const json& v) { return v.is_number() ? v.dump() : report_value(v); }
std::string exact_list(const json& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + exact(v[i]);
  return s + "]";
}

// A URDF robot: its joints and links as the file writes them, then what was merged.
void urdf_tables(std::ostringstream& o, const json& robot) {
  const json& bodies = robot.at("bodies");
  o << "Joints and links as the URDF writes them (numbers in full: compare them with the file). Gravity "
    << list(robot.at("gravity_m_s2")) << " m/s².\n\n";
  table_head(o, {"joint", "URDF joint", "origin xyz [m]", "origin rpy [rad]", "axis", "torque limit [N m]",
                 "q range [rad]", "q̇ limit [rad/s]"});
  for (size_t i = 0; i < robot.at("urdf").size(); ++i) {
    const json& u = robot.at("urdf")[i];
    const json& b = bodies.at(i);
    row(o, {num(b.at("joint")), "`" + u.at("joint").get<std::string>() + "`", exact_list(u.at("origin_xyz_m")),
            exact_list(u.at("origin_rpy_rad")), exact_list(u.at("axis")), num(b.at("torque_limit_Nm"), "none"),
            "[" + num(b.at("q_min_rad"), "-∞") + ", " + num(b.at("q_max_rad"), "∞") + "]",
            num(b.value("qd_limit_rad_s", json(nullptr)), "none")});
  }
  o << "\nEach link's own `<inertial>` (inertia about its centre of mass, in the `<inertial>` origin's axes):\n\n";
  table_head(o, {"link", "mass [kg]", "origin xyz [m]", "origin rpy [rad]", "ixx, ixy, ixz, iyy, iyz, izz [kg m²]"});
  for (const json& u : robot.at("urdf")) {
    const json& in = u.at("inertial");
    if (in.is_null()) {
      row(o, {"`" + u.at("link").get<std::string>() + "`", "none", "", "", ""});
      continue;
    }
    row(o, {"`" + u.at("link").get<std::string>() + "`", exact(in.at("mass_kg")), exact_list(in.at("origin_xyz_m")),
            exact_list(in.at("origin_rpy_rad")), exact_list(in.at("inertia_kgm2"))});
  }
  o << "\nEach body after merging what is rigidly attached to it (link frame axes; inertia about the merged centre of "
       "mass):\n\n";
  table_head(o, {"link", "merged into it", "mass [kg]", "centre of mass [m]", "ixx, ixy, ixz, iyy, iyz, izz [kg m²]"});
  for (const json& u : robot.at("urdf")) {
    std::string merged;
    for (const json& m : u.at("merged")) merged += (merged.empty() ? "" : "; ") + m.get<std::string>();
    row(o, {"`" + u.at("link").get<std::string>() + "`", merged.empty() ? "nothing" : merged,
            exact(u.at("merged_mass_kg")), exact_list(u.at("merged_com_m")), exact_list(u.at("merged_inertia_kgm2"))});
  }
  o << "\nTool offset in the tip link's frame (engine convention): " << list(robot.at("tool_m")) << " m.\n";
}

void model_tables(std::ostringstream& o, const json& j) {
  o << "## Robot and uncertainty set\n\n";
  if (j.at("robot").contains("urdf") && !j.at("robot").at("urdf").empty()) {
    urdf_tables(o, j.at("robot"));
  } else {
    o << "Body frames in the engine's convention (joint i turns about its body's z axis; `docs/spec.md`). Gravity "
      << list(j.at("robot").at("gravity_m_s2")) << " m/s², tool offset " << list(j.at("robot").at("tool_m")) << " m.\n\n";
    table_head(o, {"joint", "body", "mass [kg]", "centre of mass [m]", "inertia diag [kg m²]", "placement [m]",
                   "torque limit [N m]", "q range [rad]"});
    for (const json& b : j.at("robot").at("bodies"))
      row(o, {num(b.at("joint")), b.at("name").get<std::string>(), num(b.at("mass_kg")), list(b.at("com_m")),
              list(b.at("inertia_diag_kgm2")), list(b.at("placement_m")), num(b.at("torque_limit_Nm"), "none"),
              "[" + num(b.at("q_min_rad"), "-∞") + ", " + num(b.at("q_max_rad"), "∞") + "]"});
  }
  if (j.at("robot").contains("load_notes") && !j.at("robot").at("load_notes").empty()) {
    o << "\nAs loaded from the URDF:\n\n";
    for (const json& n : j.at("robot").at("load_notes")) o << "- " << n.get<std::string>() << "\n";
  }
  bool drive = false;
  for (const json& b : j.at("robot").at("bodies"))
    drive = drive || b.value("armature_kgm2", 0.0) != 0 || b.value("viscous_Nms_rad", 0.0) != 0 ||
            b.value("coulomb_Nm", 0.0) != 0;
  if (drive) {
    o << "\nDrive train (docs/spec.md): armature added to D's diagonal, friction to h.\n\n";
    table_head(o, {"joint", "armature [kg m²]", "viscous [N m s/rad]", "Coulomb [N m]"});
    for (const json& b : j.at("robot").at("bodies"))
      row(o, {num(b.at("joint")), num(b.at("armature_kgm2")), num(b.at("viscous_Nms_rad")), num(b.at("coulomb_Nm"))});
  }
  const json& u = j.at("uncertainty");
  o << "\nUncertainty set: each relative parameter error independently within ± its bound; payload "
    << num(u.at("payload_min_kg")) << " to " << num(u.at("payload_max_kg")) << " kg at the tool frame. The simulated "
       "plant is the spec's `true_plant` point.\n\n";
  table_head(o, {"parameter", "bound [%]", "true plant [%]"});
  for (const json& p : u.at("parameters"))
    row(o, {"`" + p.at("name").get<std::string>() + "`", num(p.at("bound_percent")), num(p.at("true_plant_percent"))});
  const json& g = j.at("gains");
  o << "\nGains of the proposed controllers: K_v = " << list(g.at("kv")) << " 1/s, K_p = " << list(g.at("kp"))
    << " 1/s², k_s = " << num(g.at("ks")) << " 1/s, **k_o = " << num(g.at("ko")) << " rad/s²**, γ = " << num(g.at("gamma"))
    << " rad/s, Δ = " << num(g.at("delta")) << " rad/s, ρ = " << num(g.at("rho")) << " 1/s. CTM: K_v = "
    << list(j.at("ctm").at("kv")) << " 1/s, K_p = " << list(j.at("ctm").at("kp")) << " 1/s². Trajectory: "
    << j.at("trajectory").at("type").get<std::string>() << " from " << list(j.at("trajectory").at("q_init")) << " to "
    << list(j.at("trajectory").at("q_final")) << " rad in " << num(j.at("trajectory").at("duration_s")) << " s.\n\n";
}

void lemma_tables(std::ostringstream& o, const json& j) {
  const json& L = j.at("analysis").at("lemma");
  o << "## Lemma constants\n\n";
  table_head(o, {"constant", "value", "unit", "where"});
  row(o, {"‖A‖", num(L.at("norm_A")), "1/s", "(7), (9)"});
  row(o, {"decay rate −max Re λ(A)", num(L.at("decay_rate")), "1/s", "(8)"});
  row(o, {"κ", num(L.at("kappa")), "1/s", L.at("kappa_chosen").get<bool>() ? "(8), chosen to minimise ε" : "(8), given"});
  row(o, {"g (certified sup ‖e^{At}‖e^{κt})", num(L.at("g")), "1", "(8)"});
  row(o, {"g attained", num(L.at("g_attained")), "1", "at t = " + num(L.at("t_g")) + " s"});
  row(o, {"μ = ‖A‖/κ", num(L.at("mu")), "1", "(18)"});
  row(o, {"α* = μ/(1+μ)", num(L.at("alpha_star")), "1", "Lemma 2 (corrected)"});
  row(o, {"T", num(L.at("T")), "s", "(19)"});
  row(o, {"log10 ε", num(L.at("log10_epsilon")), "1", "(17)"});
  row(o, {"ε_tight", num(L.at("epsilon_tight")), "1", "notes.md (tight)"});
  row(o, {"L_e", num(L.at("L_e")), "s", "notes.md (split): ‖e‖ [rad] ≤ L_e γ [rad/s]"});
  row(o, {"L_ė", num(L.at("L_edot")), "1", "notes.md (split)"});
  row(o, {"ε_tight,∞ / L_e,∞ / L_ė,∞", num(L.at("epsilon_tight_inf")) + " / " + num(L.at("L_e_inf")) + " / " + num(L.at("L_edot_inf")),
          "per joint", "Theorem 2 box"});
  const json& run0 = j.at("analysis").at("runs")[0].at("variants");
  o << "\nThe neighbourhood of x_d each variant certifies while ‖s‖ ≤ γ (2-norm form for Theorem 1, per-joint box for "
       "Theorem 2):\n\n";
  table_head(o, {"variant", "2-norm set", "box: |e_i| ≤ [rad]", "box: |ė_i| ≤ [rad/s]"});
  for (const char* v : lemma_variant_keys()) {
    if (!run0.contains(v)) continue;
    const json& n = run0.at(v).at("neighbourhood");
    const std::string ball = n.at("joint_ball").get<bool>()
                                 ? "‖x − x_d‖ ≤ " + num(n.at("radius_state"), std::string("10^" + num(j.at("analysis").at("lemma").at("log10_paper_radius"))).c_str())
                                 : "‖e‖ ≤ " + num(n.at("radius_e_rad")) + " rad, ‖ė‖ ≤ " + num(n.at("radius_edot_rad_s")) + " rad/s";
    row(o, {v, ball, num(n.at("box_e_rad"), "∞"), num(n.at("box_edot_rad_s"), "∞")});
  }
  o << "\n";
}

}  // namespace

void simulation_tables(std::ostringstream& o, const json& j);  // report_markdown_sim.cpp
void bounds_tables(std::ostringstream& o, const json& j);      // report_markdown_bounds.cpp
void conditions_tables(std::ostringstream& o, const json& j);
void sweep_and_errata(std::ostringstream& o, const json& j);

std::string report_markdown(const std::string& text) {
  const json j = json::parse(text);
  std::ostringstream o;
  header(o, j);
  conclusion(o, j);
  model_tables(o, j);
  lemma_tables(o, j);
  bounds_tables(o, j);
  conditions_tables(o, j);
  simulation_tables(o, j);
  sweep_and_errata(o, j);
  return o.str();
}

}  // namespace cdcsynth
