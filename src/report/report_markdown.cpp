// report.md, rendered from report.json's text alone: every number printed here is a value
// of that JSON (tests/report_test.cpp checks it), formatted by report_number().
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/report/output.hpp"
#include "cdcsynth/report/report.hpp"

namespace cdcsynth {

std::string report_number(double v) {
  if (!std::isfinite(v)) return v > 0 ? "∞" : v < 0 ? "-∞" : "NaN";
  char buf[40];
  if (v == std::floor(v) && std::fabs(v) < 1e9) std::snprintf(buf, sizeof buf, "%.0f", v);
  else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

namespace {

using nlohmann::json;

std::string num(const json& v, const char* null_text = "—") {
  if (v.is_number()) return report_number(v.get<double>());
  return null_text;
}

std::string list(const json& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + num(v[i]);
  return out + "]";
}

std::string yes(bool b) { return b ? "yes" : "no"; }

void row(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_row(o, cells); }
void table_head(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_table_head(o, cells); }

const char* kKinds[] = {"N", "M", "N_inf", "M_inf"};
const char* kVariants[] = {"paper", "tight", "split"};

void figure(std::ostringstream& o, const json& plots, const std::string& section, const json* tbeta = nullptr) {
  for (const json& p : plots)
    if (p["section"] == section && (!tbeta || (p.contains("tbeta_s") && p["tbeta_s"] == *tbeta)))
      o << "![" << p["caption"].get<std::string>() << "](" << p["file"].get<std::string>() << ")\n\n*"
        << p["caption"].get<std::string>() << ".*\n\n";
}

void header(std::ostringstream& o, const json& j) {
  const json& m = j["meta"];
  o << "# cdcsynth report: " << m["spec_name"].get<std::string>() << "\n\n"
    << "| reproducibility | |\n|---|---|\n"
    << "| tool | " << m["tool"].get<std::string>() << " " << m["version"].get<std::string>() << " |\n"
    << "| spec | `" << m["spec_path"].get<std::string>() << "` |\n"
    << "| spec SHA-256 | `" << m["spec_sha256"].get<std::string>() << "` |\n"
    << "| seed | " << num(m["seed"]) << " |\n"
    << "| budget | " << num(m["budget"]) << " evaluations per bound (paper variant: "
    << num(j["analysis"]["paper_budget_fraction"]) << " of it) |\n"
    << "| command | `" << m["command_line"].get<std::string>() << "` |\n"
    << "| date (UTC) | " << m["date_utc"].get<std::string>() << " |\n\n"
    << "Every number below is read from `report.json` beside this file, which `cdcsynth report` wrote in the "
       "same run; `docs/report.md` explains each one.\n\n";
}

void conclusion(std::ostringstream& o, const json& j) {
  const json& check = j["analysis"]["check"];
  const double ko = j["gains"]["ko"], gamma = j["gains"]["gamma"];
  o << "## Conclusion\n\n";
  if (check["certified"].get<bool>()) {
    o << "- **Certified (if the sampled maxima are the true ones):** the spec's gains (k_o = " << num(ko)
      << " rad/s²) satisfy a gain condition at every analysed T_β:\n";
    for (const json& c : check["certified_by"]) o << "  - " << c.get<std::string>() << "\n";
  } else {
    o << "- **Not certified:** no gain condition holds for the spec's k_o = " << num(ko)
      << " rad/s² at every analysed T_β. Nearest fix: " << check["nearest_fix"].get<std::string>() << ".\n";
    if (!check["certified_by"].empty()) {
      o << "  Conditions that do hold at some T_β:\n";
      for (const json& c : check["certified_by"]) o << "  - " << c.get<std::string>() << "\n";
    }
  }
  o << "- **What 'certified' rests on:** N, M, N∞, M∞ are maxima found by sampling and local search, so they are "
       "lower bounds of the true suprema; the k_o intervals computed from them are optimistic. Only an upper bound "
       "(interval arithmetic over the set) would make them a guarantee.\n"
    << "- **The paper's Lemma 2 is vacuous here:** ε of (17) is 10^" << num(j["lemma"]["log10_epsilon"])
    << ", so its neighbourhood has radius 10^" << num(j["lemma"]["log10_paper_radius"])
    << " and contains every configuration; the `tight` (ε_tight = " << num(j["lemma"]["epsilon_tight"])
    << ") and `split` (L_e = " << num(j["lemma"]["L_e"]) << ", L_ė = " << num(j["lemma"]["L_edot"])
    << ") variants are the rigorous replacements (notes.md).\n";
  std::string over;
  for (const json& r : j["simulation"]["runs"]) {
    if (!r.contains("within_gamma") || r["within_gamma"].get<bool>()) continue;
    const json& m = r["metrics"];
    over += std::string(over.empty() ? "" : "; ") + r["controller"].get<std::string>() + " at T_β = " +
            num(r["tbeta_ms"]) + " ms, " + num(r["payload_kg"]) + " kg: " +
            (m.is_null() ? "diverged" : num(m[r["s_claim"].get<std::string>()]) + " rad/s");
  }
  o << "- **What only simulation supports:** on the spec's true plant, the proposed controllers keep the theorem's "
       "‖s‖ within γ = " << num(gamma) << " rad/s in " << num(j["simulation"]["proposed_runs_within_gamma"]) << " of "
    << num(j["simulation"]["proposed_runs"]) << " runs"
    << (over.empty() ? "" : " (above γ: " + over + ")") << ". A simulation shows one plant and one trajectory; it "
       "certifies nothing about the rest of the uncertainty set.\n"
    << "- **Sampling:** " << j["simulation"]["sampling_flag"]["message"].get<std::string>() << "\n";
  if (j.contains("sweep")) {
    std::string any;
    for (const json& r : j["sweep"]["largest_certified_ms"])
      if (r["up_to_ms"].is_number())
        any += std::string(any.empty() ? "" : ", ") + r["condition"].get<std::string>() + " (" +
               r["variant"].get<std::string>() + ") up to " + num(r["up_to_ms"]) + " ms";
    o << "- **T_β sweep** (" << num(j["sweep"]["points"]) << " points, " << num(j["sweep"]["tbeta_ms"].front())
      << " to " << num(j["sweep"]["tbeta_ms"].back()) << " ms): "
      << (any.empty() ? "no result certifies the spec's k_o at any swept T_β" : "certified " + any) << ".\n";
  }
  o << "\n";
}

void model_tables(std::ostringstream& o, const json& j) {
  o << "## Robot and uncertainty set\n\n"
    << "Body frames in the engine's convention (joint i turns about its body's z axis; `docs/spec.md`). Gravity "
    << list(j["robot"]["gravity_m_s2"]) << " m/s², tool offset " << list(j["robot"]["tool_m"]) << " m.\n\n";
  table_head(o, {"joint", "body", "mass [kg]", "centre of mass [m]", "inertia diag [kg m²]", "placement [m]",
                 "torque limit [N m]", "q range [rad]"});
  for (const json& b : j["robot"]["bodies"])
    row(o, {num(b["joint"]), b["name"].get<std::string>(), num(b["mass_kg"]), list(b["com_m"]),
            list(b["inertia_diag_kgm2"]), list(b["placement_m"]), num(b["torque_limit_Nm"], "none"),
            "[" + num(b["q_min_rad"], "-∞") + ", " + num(b["q_max_rad"], "∞") + "]"});
  if (j["robot"].contains("load_notes") && !j["robot"]["load_notes"].empty()) {
    o << "\nAs loaded from the URDF:\n\n";
    for (const json& n : j["robot"]["load_notes"]) o << "- " << n.get<std::string>() << "\n";
  }
  bool drive = false;
  for (const json& b : j["robot"]["bodies"])
    drive = drive || b.value("armature_kgm2", 0.0) != 0 || b.value("viscous_Nms_rad", 0.0) != 0 ||
            b.value("coulomb_Nm", 0.0) != 0;
  if (drive) {
    o << "\nDrive train (docs/spec.md): armature added to D's diagonal, friction to h.\n\n";
    table_head(o, {"joint", "armature [kg m²]", "viscous [N m s/rad]", "Coulomb [N m]"});
    for (const json& b : j["robot"]["bodies"])
      row(o, {num(b["joint"]), num(b["armature_kgm2"]), num(b["viscous_Nms_rad"]), num(b["coulomb_Nm"])});
  }
  const json& u = j["uncertainty"];
  o << "\nUncertainty set: each relative parameter error independently within ± its bound; payload "
    << num(u["payload_min_kg"]) << " to " << num(u["payload_max_kg"]) << " kg at the tool frame. The simulated "
       "plant is the spec's `true_plant` point.\n\n";
  table_head(o, {"parameter", "bound [%]", "true plant [%]"});
  for (const json& p : u["parameters"])
    row(o, {"`" + p["name"].get<std::string>() + "`", num(p["bound_percent"]), num(p["true_plant_percent"])});
  const json& g = j["gains"];
  o << "\nGains of the proposed controllers: K_v = " << list(g["kv"]) << " 1/s, K_p = " << list(g["kp"])
    << " 1/s², k_s = " << num(g["ks"]) << " 1/s, **k_o = " << num(g["ko"]) << " rad/s²**, γ = " << num(g["gamma"])
    << " rad/s, Δ = " << num(g["delta"]) << " rad/s, ρ = " << num(g["rho"]) << " 1/s. CTM: K_v = "
    << list(j["ctm"]["kv"]) << " 1/s, K_p = " << list(j["ctm"]["kp"]) << " 1/s². Trajectory: "
    << j["trajectory"]["type"].get<std::string>() << " from " << list(j["trajectory"]["q_init"]) << " to "
    << list(j["trajectory"]["q_final"]) << " rad in " << num(j["trajectory"]["duration_s"]) << " s.\n\n";
}

void lemma_tables(std::ostringstream& o, const json& j) {
  const json& L = j["lemma"];
  o << "## Lemma constants\n\n";
  table_head(o, {"constant", "value", "unit", "where"});
  row(o, {"‖A‖", num(L["norm_A"]), "1/s", "(7), (9)"});
  row(o, {"decay rate −max Re λ(A)", num(L["decay_rate"]), "1/s", "(8)"});
  row(o, {"κ", num(L["kappa"]), "1/s", L["kappa_chosen"].get<bool>() ? "(8), chosen to minimise ε" : "(8), given"});
  row(o, {"g (certified sup ‖e^{At}‖e^{κt})", num(L["g"]), "1", "(8)"});
  row(o, {"g attained", num(L["g_attained"]), "1", "at t = " + num(L["t_g"]) + " s"});
  row(o, {"μ = ‖A‖/κ", num(L["mu"]), "1", "(18)"});
  row(o, {"α* = μ/(1+μ)", num(L["alpha_star"]), "1", "Lemma 2 (corrected)"});
  row(o, {"T", num(L["T"]), "s", "(19)"});
  row(o, {"log10 ε", num(L["log10_epsilon"]), "1", "(17)"});
  row(o, {"ε_tight", num(L["epsilon_tight"]), "1", "notes.md (tight)"});
  row(o, {"L_e", num(L["L_e"]), "1/s", "notes.md (split)"});
  row(o, {"L_ė", num(L["L_edot"]), "1", "notes.md (split)"});
  row(o, {"ε_tight,∞ / L_e,∞ / L_ė,∞", num(L["epsilon_tight_inf"]) + " / " + num(L["L_e_inf"]) + " / " + num(L["L_edot_inf"]),
          "per joint", "Theorem 2 box"});
  const json& run0 = j["analysis"]["runs"][0]["variants"];
  o << "\nThe neighbourhood of x_d each variant certifies while ‖s‖ ≤ γ (2-norm form for Theorem 1, per-joint box for "
       "Theorem 2):\n\n";
  table_head(o, {"variant", "2-norm set", "box: |e_i| ≤ [rad]", "box: |ė_i| ≤ [rad/s]"});
  for (const char* v : kVariants) {
    if (!run0.contains(v)) continue;
    const json& n = run0[v]["neighbourhood"];
    const std::string ball = n["joint_ball"].get<bool>()
                                 ? "‖x − x_d‖ ≤ " + num(n["radius_state"], std::string("10^" + num(j["lemma"]["log10_paper_radius"])).c_str())
                                 : "‖e‖ ≤ " + num(n["radius_e_rad"]) + " rad, ‖ė‖ ≤ " + num(n["radius_edot_rad_s"]) + " rad/s";
    row(o, {v, ball, num(n["box_e_rad"], "∞"), num(n["box_edot_rad_s"], "∞")});
  }
  o << "\n";
}

void bounds_tables(std::ostringstream& o, const json& j) {
  o << "## Disturbance bounds N, M (37)–(38), N∞, M∞ (57)–(58)\n\n"
    << "Each value is the largest found by quasi-random sampling then local refinement: a **lower bound** of the "
       "true maximum. `vacuous` marks a maximum over a neighbourhood that contains every configuration.\n\n";
  for (const json& run : j["analysis"]["runs"]) {
    o << "### T_β = " << num(run["tbeta_ms"]) << " ms\n\n";
    table_head(o, {"variant", "N [rad/s²]", "M [1]", "N∞ [rad/s²]", "M∞ [1]"});
    for (const auto& [v, va] : run["variants"].items()) {
      std::vector<std::string> cells{v};
      for (const char* k : kKinds)
        cells.push_back(num(va["bounds"][k]["value"]) + (va["bounds"][k]["vacuous"].get<bool>() ? " (vacuous)" : ""));
      row(o, cells);
    }
    o << "\nWhere each maximum was attained (the full point, with the parameter errors, is in report.json):\n\n";
    table_head(o, {"variant", "bound", "value", "t [s]", "q [rad]", "q' [rad/s]", "s [rad/s]", "payload [kg]",
                   "evaluations", "best at", "refined by"});
    for (const auto& [v, va] : run["variants"].items())
      for (const char* k : kKinds) {
        const json& b = va["bounds"][k];
        const json& a = b["argmax"];
        row(o, {v, k, num(b["value"]), num(a["t"]), list(a["q"]), list(a["qd"]), list(a["s"]), num(a["payload_kg"]),
                num(b["evaluations"]), num(b["best_at"]), b["refinement"].get<std::string>()});
      }
    o << "\n";
    figure(o, j["plots"], "bounds", &run["tbeta_s"]);
  }
}

void conditions_tables(std::ostringstream& o, const json& j) {
  const double ko = j["gains"]["ko"];
  o << "## Gain conditions on k_o\n\n"
    << "Each condition gives an interval for k_o from the bounds above (optimistic, since the bounds are lower "
       "bounds); a result certifies the spec's gains when k_o = " << num(ko)
    << " rad/s² lies inside and the initial conditions hold.\n\n";
  for (const json& run : j["analysis"]["runs"]) {
    o << "### T_β = " << num(run["tbeta_ms"]) << " ms\n\n";
    table_head(o, {"condition", "variant", "k_o > [rad/s²]", "k_o < [rad/s²]", "non-empty", "contains k_o",
                   "initial conditions", "certified"});
    for (int c = 0; c < 4; ++c)
      for (const auto& [v, va] : run["variants"].items()) {
        const json& k = va["conditions"][c];
        row(o, {k["label"].get<std::string>(), v, num(k["lower"], "∞"), num(k["upper"], "∞"), yes(k["feasible"]),
                yes(k["contains_ko"]), yes(k["initial_ok"]),
                std::string(k["certified"].get<bool>() ? "**yes**" : "no") + (k["vacuous"].get<bool>() ? " (vacuous)" : "")});
      }
    o << "\n";
  }
}

}  // namespace

void simulation_tables(std::ostringstream& o, const json& j);  // report_markdown_sim.cpp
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
