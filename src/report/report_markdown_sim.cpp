// report.md, second half: the simulation in the paper's Table II format, the T_beta sweep
// and the errata. Rendered from report.json only, like report_markdown.cpp.
#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/io/output.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/report/report.hpp"

namespace cdcsynth {
namespace {

using nlohmann::json;

std::string num(const json& v, const char* null_text = "—") { return report_value(v, null_text); }

void row(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_row(o, cells); }
void table_head(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_table_head(o, cells); }

std::string column_label(const json& run) {
  const std::string c = run.at("controller");
  const std::string name = controller_info(c, "simulation.runs.controller").label;
  return run.at("tbeta_ms").is_null() ? name : name + ", T_β = " + num(run.at("tbeta_ms")) + " ms";
}

}  // namespace

void simulation_tables(std::ostringstream& o, const json& j) {
  const json& sim = j.at("simulation");
  o << "## Simulation (the paper's Table II format)\n\n"
    << "Plant: the spec's `true_plant` point plus the payload; model: the spec's robot without payload. T_α = "
    << num(sim.at("talpha_ms")) << " ms, RK4 step " << num(sim.at("rk4_step_ms")) << " ms, T_γ = " << num(sim.at("tgamma_ms"))
    << " ms (CTM timing `" << sim.at("ctm_timing").get<std::string>() << "`). θ and τ are sums over the joints of the "
       "per-joint max |·| and rms over the samples t = k T_α (`docs/simulation.md`).\n\n";
  std::vector<std::string> columns;
  std::vector<double> payloads;
  for (const json& r : sim.at("runs")) {
    if (std::find(columns.begin(), columns.end(), column_label(r)) == columns.end()) columns.push_back(column_label(r));
    if (std::find(payloads.begin(), payloads.end(), r.at("payload_kg").get<double>()) == payloads.end())
      payloads.push_back(r.at("payload_kg"));
  }
  const char* keys[] = {"theta_max_deg", "theta_rms_deg", "tau_max_Nm", "tau_rms_Nm", "s_max", "s_max_inf", "tau_variation_Nm"};
  const char* labels[] = {"θ_M [deg]", "θ_rms [deg]", "τ_M [N m]", "τ_rms [N m]", "max ‖s‖ [rad/s]", "max ‖s‖∞ [rad/s]",
                          "TV(τ) [N m]"};
  std::vector<std::string> head{"payload [kg]", "metric"};
  head.insert(head.end(), columns.begin(), columns.end());
  table_head(o, head);
  for (double kg : payloads)
    for (int k = 0; k < 7; ++k) {
      std::vector<std::string> cells{k == 0 ? num(json(kg)) : "", labels[k]};
      for (const std::string& col : columns) {
        std::string cell = "—";
        for (const json& r : sim.at("runs"))
          if (r.at("payload_kg").get<double>() == kg && column_label(r) == col)
            cell = r.at("metrics").is_null() ? "diverged" : num(r.at("metrics").at(keys[k]));
        cells.push_back(cell);
      }
      o << "";
      row(o, cells);
    }
  o << "\nθ_M, θ_rms, τ_M, τ_rms are the quantities of the paper's Table II. Theorem 1 claims ‖s‖ ≤ γ = " << num(j.at("gains").at("gamma")) << " rad/s, Theorem 2 ‖s‖∞ ≤ γ. "
       "TV(τ) is the torque's total variation, a measure of chattering. "
    << sim.at("sampling_flag").at("message").get<std::string>() << "\n\n";
  for (const json& p : j.at("plots"))
    if (p.at("section") == "simulation")
      o << "![" << p.at("caption").get<std::string>() << "](" << p.at("file").get<std::string>() << ")\n\n*"
        << p.at("caption").get<std::string>() << ".*\n\n";
}

void sweep_and_errata(std::ostringstream& o, const json& j) {
  if (j.contains("sweep")) {
    const json& s = j.at("sweep");
    const std::string dir = s.at("folder");
    o << "## T_β sweep\n\n"
      << num(s.at("points")) << " points from " << num(s.at("tbeta_ms").front()) << " to " << num(s.at("tbeta_ms").back())
      << " ms, budget " << num(s.at("identity").at("budget")) << " evaluations per bound and point, seed "
      << num(s.at("identity").at("seed")) << " (folder `" << dir << "`: `sweep.csv`, `sweep.json`). "
      << (s.at("certify").get<bool>()
              ? "Largest T_β at which each result is **certified** (from the proven upper bounds of N, M, N∞, M∞) and, "
                "separately, the largest at which it passes with the sampled lower bounds (optimistic: it holds only "
                "if the sampled maxima are the true ones)"
              : "The sweep computed no upper bounds (`--no-certify`): nothing is certified; the largest T_β at which "
                "each result passes with the sampled lower bounds (optimistic)")
      << "; 'up to' also needs every smaller swept T_β to pass. " << s.at("note").get<std::string>() << ".\n\n";
    table_head(o, {"condition", "variant", "certified: largest T_β [ms]", "certified: every T_β up to [ms]",
                   "certified: points", "sampled (optimistic): largest T_β [ms]", "sampled: up to [ms]", "sampled: points"});
    const json& certified = s.at("largest_certified_ms");
    const json& sampled = s.at("largest_sampled_optimistic_ms");
    for (size_t k = 0; k < sampled.size(); ++k) {
      const json& q = sampled[k];
      std::vector<std::string> cells{q.at("condition").get<std::string>(), q.at("variant").get<std::string>()};
      if (k < certified.size())
        for (const char* key : {"largest_ms", "up_to_ms"}) cells.push_back(num(certified[k].at(key), "none"));
      else
        cells.insert(cells.end(), {"not computed", "not computed"});
      cells.push_back(k < certified.size() ? num(certified[k].at("passing_points")) : "—");
      for (const char* key : {"largest_ms", "up_to_ms"}) cells.push_back(num(q.at(key), "none"));
      cells.push_back(num(q.at("passing_points")));
      row(o, cells);
    }
    o << "\nSimulation on the true plant: the largest T_β up to which the theorem's ‖s‖ stays within γ:\n\n";
    table_head(o, {"controller", "norm", "payload [kg]", "every T_β up to [ms]"});
    for (const json& r : s.at("simulation_within_gamma_ms"))
      row(o, {r.at("controller").get<std::string>(), r.at("metric").get<std::string>(),
              r.at("payload_kg").is_null() ? "every payload" : num(r.at("payload_kg")), num(r.at("up_to_ms"), "none")});
    o << "\n";
    const char* files[][2] = {{"sweep_bounds.svg", "N, M, N∞, M∞ against T_β: attained lower and proven upper bounds"},
                              {"sweep_ko.svg", "k_o intervals against T_β, with the spec's k_o"},
                              {"sweep_error.svg", "simulated θ_M and max ‖s‖ against T_β, with γ"}};
    for (const auto& f : files) o << "![" << f[1] << "](" << dir << "/" << f[0] << ")\n\n*" << f[1] << ".*\n\n";
  }
  o << "## Errata applied\n\nThe tool implements these corrected forms of the paper's equations (re-derived; cdcsynth's `docs/analysis.md` and `docs/simulation.md` give the derivations):\n\n";
  table_head(o, {"where", "as printed", "as implemented", "used by"});
  for (const json& e : j.at("errata"))
    row(o, {e.at("where").get<std::string>(), "`" + e.at("printed").get<std::string>() + "`",
            "`" + e.at("corrected").get<std::string>() + "`", e.at("used_by").get<std::string>()});
  o << "\n## How these numbers were computed\n\n"
       "- Lemma constants: closed forms and a certified search for g(κ) (`docs/analysis.md`).\n"
       "- Bounds: scrambled Halton samples over t, the variant's neighbourhood, the s-set and the uncertainty set, then "
       "BOBYQA (boxes) and Ipopt (balls) from the best samples; the budget is split 3/4 sampling, 1/4 refinement.\n"
       "- Conditions: (39), (48), (60), (69) evaluated on those bounds (`src/analysis/conditions.cpp`).\n"
       "- Simulation: RK4 plant between controller ticks, multi-rate feedforward held over T_β "
       "(`docs/simulation.md`).\n- Report: `docs/report.md`.\n";
}

}  // namespace cdcsynth
