// The printouts of `simulate`: the table of runs, its JSON, the validation's JSON and the
// torque-limit warnings.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/schema/encode.hpp"
#include "cdcsynth/report/printouts.hpp"
#include "cdcsynth/report/table2.hpp"

namespace cdcsynth {
namespace {

std::string cell(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  return buf;
}

void printf_to(std::string& out, const char* format, const char* text) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, text);
  out += buf;
}

nlohmann::json worst_json(const Worst& w) {
  return {{"ratio", std::isfinite(w.ratio) ? nlohmann::json(w.ratio) : nlohmann::json("inf")},
          {"t_s", w.t}, {"payload_kg", w.point.payload}, {"relative", w.point.relative},
          {"diverged", w.diverged}};
}

}  // namespace

std::string simulation_table_text(const std::vector<RunResult>& runs, double gamma) {
  const ResultGrid g = make_grid(runs);
  std::string o;
  char head[64];
  std::snprintf(head, sizeof head, "%-8s %-16s %-11s", "payload", "metric", "unit");
  o += head;
  for (const auto& c : g.columns) printf_to(o, " %22s", c.label.c_str());
  o += "\n";
  std::vector<MetricField> rows = table_metrics();
  for (const auto& m : extra_metrics()) rows.push_back(m);
  for (size_t p = 0; p < g.payloads.size(); ++p) {
    for (size_t r = 0; r < rows.size(); ++r) {
      const std::string payload = r == 0 ? cell(g.payloads[p]) + " kg" : "";
      printf_to(o, "%-8s", payload.c_str());
      printf_to(o, " %-16s", rows[r].label);
      printf_to(o, " %-11s", rows[r].unit);
      const std::string key = rows[r].key;
      for (size_t c = 0; c < g.columns.size(); ++c) {
        const RunResult* run = g.cells[p][c];
        const double value = run ? run->metrics.*rows[r].member : 0.0;
        std::string text = run ? cell(value) : "-";
        // ||s|| <= gamma is the claim of Theorem 1 (2-norm) and Theorem 2 (inf-norm).
        if (run) {
          const ControllerInfo& info = controller_info(g.columns[c].controller);
          const bool claim = !info.ctm && key == (info.infinity_norm ? "s_max_inf" : "s_max");
          if (claim && value > gamma) text += " >gamma";
        }
        printf_to(o, " %22s", text.c_str());
      }
      o += "\n";
    }
    o += "\n";
  }
  return o;
}

nlohmann::json simulation_json(const Spec& spec, const std::vector<RunResult>& runs, const SamplingFlag& flag) {
  nlohmann::json j;
  j["spec"] = spec.path;
  j["talpha_s"] = spec.sampling.talpha;
  j["rk4_step_s"] = spec.sampling.talpha / spec.sampling.substeps;
  j["tgamma_s"] = spec.ctm.tgamma;
  j["ctm_timing"] = spec.ctm.timing;
  j["gamma"] = spec.gains.gamma;
  j["delta"] = spec.gains.delta;
  j["gains"] = to_json(spec.gains, 0.0);  // the proposed controllers' gains as run (overrides applied)
  j["gains"].erase("rho");
  j["gains"]["units"].erase("rho");
  nlohmann::json plant = nlohmann::json::object();
  for (int k = 0; k < spec.uncertainty.size(); ++k)
    plant[spec.uncertainty.parameters[k].name()] = spec.true_plant.relative[k];
  j["true_plant_relative"] = plant;
  j["sampling_flag"] = {{"gain_times_talpha", flag.gain_times_talpha}, {"level", flag.level},
                        {"message", flag.message}};
  j["runs"] = nlohmann::json::array();
  for (const RunResult& r : runs) {
    nlohmann::json run = to_json(r.c);
    run["metrics"] = to_json(r.metrics);
    j["runs"].push_back(run);
  }
  nlohmann::json units = nlohmann::json::object();
  for (const MetricField& f : metric_fields()) units[f.key] = f.unit;
  units["tau_max_per_joint_Nm"] = "N m";
  units["saturated_fraction_per_joint"] = "1";
  units["qd_max_per_joint_rad_s"] = "rad/s";
  units["velocity_exceeded_fraction_per_joint"] = "1";
  j["units"] = units;
  return j;
}

nlohmann::json validation_json(const ValidationReport& r) {
  nlohmann::json j;
  j["gamma"] = r.gamma;
  j["corners"] = r.corners;
  j["corners_sampled"] = r.corners_sampled;
  j["random_points"] = r.random_points;
  j["lemma"] = to_json(r.lemma, r.gamma);
  j["certification_source"] = r.analysis_ran ? "run_analysis at the spec's gains (as cdcsynth check)"
                                              : "none (analysis not run)";
  j["theorem_claim_violated"] = r.theorem_claim_violated;
  j["certified_claim_violated"] = r.certified_claim_violated;
  j["lemma_implication_violated"] = r.lemma_implication_violated;
  j["checks"] = nlohmann::json::array();
  for (const ControllerCheck& c : r.checks) {
    nlohmann::json cj{{"controller", c.controller}, {"tbeta_s", *c.tbeta_s},
                      {"infinity_norm", c.infinity_norm}, {"runs", c.runs},
                      {"diverged", c.diverged}, {"s_over_gamma", worst_json(c.s)}};
    for (const VariantCheck& v : c.variants)
      cj["variants"][to_string(v.variant)] = {{"theorem_neighbourhood", worst_json(v.theorem)},
                                              {"lemma_implication", worst_json(v.lemma)},
                                              {"lemma_violated", v.lemma_violated},
                                              {"certified_by", v.certified_by.empty() ? nlohmann::json(nullptr)
                                                                                       : nlohmann::json(v.certified_by)},
                                              {"certified_violated", v.certified_violated}};
    j["checks"].push_back(cj);
  }
  return j;
}

std::vector<std::string> torque_limit_warnings(const Spec& spec, const std::vector<RunResult>& runs) {
  std::vector<std::string> out;
  for (const RunResult& r : runs)
    for (int i = 0; i < spec.dof(); ++i) {
      const double limit = i < int(spec.robot.torque_limit.size()) ? spec.robot.torque_limit[i] : INFINITY;
      if (r.metrics.tau_max_per_joint[i] > limit) {
        std::ostringstream o;
        o << r.c.controller << " (payload " << r.c.payload_kg << " kg): joint " << i + 1 << " needs "
          << r.metrics.tau_max_per_joint[i] << " N m, above its limit " << limit << " N m, at "
          << 100 * r.metrics.saturated_fraction[i] << " % of the ticks ("
          << (r.c.saturate ? "saturated to the limit" : "not saturated: --no-saturation") << ")";
        out.push_back(o.str());
      }
      const double vlimit = i < int(spec.robot.qd_limit.size()) ? spec.robot.qd_limit[i] : INFINITY;
      if (r.metrics.qd_max_per_joint[i] > vlimit) {
        std::ostringstream o;
        o << r.c.controller << " (payload " << r.c.payload_kg << " kg): joint " << i + 1 << " reaches "
          << r.metrics.qd_max_per_joint[i] << " rad/s, above its velocity limit " << vlimit << " rad/s, at "
          << 100 * r.metrics.velocity_exceeded_fraction[i] << " % of the ticks";
        out.push_back(o.str());
      }
    }
  return out;
}

}  // namespace cdcsynth
