// cdcsynth simulate: closed-loop multi-rate simulation of the spec's controllers (Table II),
// one run's time series (--csv), or validation of the analysis' claims (--validate).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/model/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/report/output.hpp"
#include "cdcsynth/sim/recorder.hpp"
#include "cdcsynth/sim/table.hpp"
#include "cdcsynth/sim/validation.hpp"
#include "command.hpp"

namespace cdcsynth::cli {
namespace {

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<double> tbeta_list(const std::string& text) {
  std::vector<double> out;
  for (const std::string& item : split_names(text)) out.push_back(duration_option("--tbeta", item));
  return out;
}

std::string cell(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  return buf;
}

void print_table(const std::vector<RunResult>& runs, double gamma) {
  const ResultGrid g = make_grid(runs);
  std::printf("%-8s %-16s %-11s", "payload", "metric", "unit");
  for (const auto& c : g.columns) std::printf(" %22s", c.label.c_str());
  std::printf("\n");
  std::vector<MetricInfo> rows = table_metrics();
  for (const auto& m : extra_metrics()) rows.push_back(m);
  for (size_t p = 0; p < g.payloads.size(); ++p) {
    for (size_t r = 0; r < rows.size(); ++r) {
      const std::string payload = r == 0 ? cell(g.payloads[p]) + " kg" : "";
      std::printf("%-8s %-16s %-11s", payload.c_str(), rows[r].label.c_str(), rows[r].unit.c_str());
      for (size_t c = 0; c < g.columns.size(); ++c) {
        const RunResult* run = g.cells[p][c];
        std::string text = run ? cell(metric_value(run->metrics, rows[r].key)) : "-";
        // ||s|| <= gamma is the claim of Theorem 1 (2-norm) and Theorem 2 (inf-norm).
        const bool thm2 = run && g.columns[c].controller.rfind("theorem2", 0) == 0;
        const bool thm1 = run && g.columns[c].controller.rfind("theorem1", 0) == 0;
        if (run && ((rows[r].key == "s_max" && thm1) || (rows[r].key == "s_max_inf" && thm2)) &&
            metric_value(run->metrics, rows[r].key) > gamma)
          text += " >gamma";
        std::printf(" %22s", text.c_str());
      }
      std::printf("\n");
    }
    std::printf("\n");
  }
}

nlohmann::json metrics_json(const RunMetrics& m) {
  return {{"theta_max_deg", m.theta_max_deg},     {"theta_rms_deg", m.theta_rms_deg},
          {"tau_max_Nm", m.tau_max_Nm},           {"tau_rms_Nm", m.tau_rms_Nm},
          {"s_max", m.s_max},                     {"s_max_inf", m.s_max_inf},
          {"x_err_max", m.x_err_max},             {"e_max_inf_rad", m.e_max_inf},
          {"edot_max_inf_rad_s", m.edot_max_inf}, {"tau_variation_Nm", m.tau_variation_Nm},
          {"tau_max_per_joint_Nm", m.tau_max_per_joint}, {"samples", m.samples},
          {"saturated_fraction_per_joint", m.saturated_fraction},
          {"qd_max_per_joint_rad_s", m.qd_max_per_joint},
          {"velocity_exceeded_fraction_per_joint", m.velocity_exceeded_fraction}};
}

nlohmann::json runs_json(const Spec& spec, const std::string& path, const std::vector<RunResult>& runs,
                         const SamplingFlag& flag) {
  nlohmann::json j;
  j["spec"] = path;
  j["talpha_s"] = spec.sampling.talpha;
  j["rk4_step_s"] = spec.sampling.talpha / spec.sampling.substeps;
  j["tgamma_s"] = spec.ctm.tgamma;
  j["ctm_timing"] = spec.ctm.timing;
  j["gamma"] = spec.gains.gamma;
  j["delta"] = spec.gains.delta;
  nlohmann::json plant;
  for (int k = 0; k < spec.uncertainty.size(); ++k)
    plant[spec.uncertainty.parameters[k].name()] = spec.true_plant.relative[k];
  j["true_plant_relative"] = plant;
  j["sampling_flag"] = {{"gain_times_talpha", flag.gain_times_talpha}, {"level", flag.level},
                        {"message", flag.message}};
  j["runs"] = nlohmann::json::array();
  for (const RunResult& r : runs) {
    nlohmann::json run;
    run["controller"] = r.c.controller;
    run["payload_kg"] = r.c.payload_kg;
    run["tbeta_s"] = r.c.tbeta_s ? nlohmann::json(*r.c.tbeta_s) : nlohmann::json(nullptr);
    run["interpolate_feedforward"] = r.c.interpolate_feedforward;
    run["metrics"] = metrics_json(r.metrics);
    j["runs"].push_back(run);
  }
  j["units"] = {{"theta_max_deg", "deg"}, {"theta_rms_deg", "deg"}, {"tau_max_Nm", "N m"},
                {"tau_rms_Nm", "N m"}, {"s_max", "rad/s"}, {"s_max_inf", "rad/s"},
                {"x_err_max", "rad and rad/s mixed (||[e; e']||)"}, {"tau_variation_Nm", "N m"}};
  return j;
}

nlohmann::json worst_json(const Worst& w) {
  return {{"ratio", std::isfinite(w.ratio) ? nlohmann::json(w.ratio) : nlohmann::json("inf")},
          {"t_s", w.t}, {"payload_kg", w.point.payload}, {"relative", w.point.relative},
          {"diverged", w.diverged}};
}

nlohmann::json validation_json(const ValidationReport& r) {
  nlohmann::json j;
  j["gamma"] = r.gamma;
  j["corners"] = r.corners;
  j["corners_sampled"] = r.corners_sampled;
  j["random_points"] = r.random_points;
  j["lemma"] = {{"log10_epsilon", r.lemma.log10_epsilon}, {"epsilon_tight", r.lemma.epsilon_tight},
                {"L_e", r.lemma.L_e}, {"L_edot", r.lemma.L_edot},
                {"epsilon_tight_inf", r.lemma.epsilon_tight_inf}, {"L_e_inf", r.lemma.L_e_inf},
                {"L_edot_inf", r.lemma.L_edot_inf}};
  j["certification_source"] = r.analysis_ran ? "run_analysis at the spec's gains (as cdcsynth check)"
                                              : "none (analysis not run)";
  j["theorem_claim_violated"] = r.theorem_claim_violated;
  j["certified_claim_violated"] = r.certified_claim_violated;
  j["lemma_implication_violated"] = r.certified_violation;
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

void warn_torque_limits(const Spec& spec, const std::vector<RunResult>& runs) {
  for (const RunResult& r : runs)
    for (int i = 0; i < spec.dof(); ++i) {
      const double limit = i < int(spec.robot.torque_limit.size()) ? spec.robot.torque_limit[i] : INFINITY;
      if (r.metrics.tau_max_per_joint[i] > limit)
        std::cerr << "warning: " << r.c.controller << " (payload " << r.c.payload_kg
                  << " kg): joint " << i + 1 << " needs " << r.metrics.tau_max_per_joint[i]
                  << " N m, above its limit " << limit << " N m, at "
                  << 100 * r.metrics.saturated_fraction[i] << " % of the ticks ("
                  << (r.c.saturate ? "saturated to the limit" : "not saturated: --no-saturation") << ")\n";
      const double vlimit = i < int(spec.robot.qd_limit.size()) ? spec.robot.qd_limit[i] : INFINITY;
      if (r.metrics.qd_max_per_joint[i] > vlimit)
        std::cerr << "warning: " << r.c.controller << " (payload " << r.c.payload_kg
                  << " kg): joint " << i + 1 << " reaches " << r.metrics.qd_max_per_joint[i]
                  << " rad/s, above its velocity limit " << vlimit << " rad/s, at "
                  << 100 * r.metrics.velocity_exceeded_fraction[i] << " % of the ticks\n";
    }
}

int run(const std::vector<std::string>& args) {
  po::options_description opts("Options");
  opts.add_options()
    ("controller", po::value<std::string>(), "controllers to run, comma-separated: ctm, ctm-delay, "
     "theorem1, theorem2, theorem1-combined, theorem2-combined (default: the spec's)")
    ("payload", po::value<std::string>(), "payloads, kg, comma-separated (default: the spec's)")
    ("tbeta", po::value<std::string>(), "feedforward periods T_beta, e.g. 10ms,50ms (default: the spec's)")
    ("interpolate-feedforward", "interpolate tau_ff and D^_d linearly between T_beta samples")
    ("no-saturation", "apply the commanded torques even past the joints' torque limits "
     "(default: clip them to the limits)")
    ("csv", po::value<std::string>(), "write the time series of the (single) run to this CSV file")
    ("json", po::value<std::string>(), "write every run and its metrics to this JSON file")
    ("table2-md", po::value<std::string>(), "write the Table II grid as Markdown to this file")
    ("reference", po::value<std::string>(), "with --table2-md: reference values to compare with")
    ("title", po::value<std::string>(), "with --table2-md: the section title")
    ("jobs", po::value<int>()->default_value(2), "runs simulated at once (threads)")
    ("validate", "run the proposed controllers over the uncertainty set and compare with the analysis")
    ("samples", po::value<int>()->default_value(200), "with --validate: random points of the set")
    ("seed", po::value<unsigned>(), "with --validate: random seed (default: the spec's analysis.seed)")
    ("budget", po::value<long>(), "with --validate: evaluations per bound of the analysis that says "
     "which claims are certified (default: the spec's analysis.budget)")
    ("no-analysis", "with --validate: skip the analysis (no claim counts as certified)");
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("simulate", "SPEC [--controller NAME] [--payload KG] [--tbeta T] [--csv FILE] "
                     "[--json FILE] [--validate [--samples N]]", opts, args, vm, &spec_path))
    return 0;
  const Spec spec = load_spec(spec_path);
  const std::vector<std::string> controllers =
      vm.count("controller") ? split_names(vm["controller"].as<std::string>()) : std::vector<std::string>{};
  for (const std::string& name : controllers) {
    bool known = false;
    for (const std::string& k : controller_names()) known |= k == name;
    if (!known)
      throw InputError("--controller", "'" + name + "' is not a controller; use ctm, ctm-delay, "
                       "theorem1, theorem2, theorem1-combined or theorem2-combined");
  }
  std::vector<double> payloads;
  if (vm.count("payload")) payloads = list_option("--payload", vm["payload"].as<std::string>());
  for (double m : payloads)
    if (!(m >= 0)) throw InputError("--payload", "payloads must be >= 0 kg");
  const std::vector<double> tbetas =
      vm.count("tbeta") ? tbeta_list(vm["tbeta"].as<std::string>()) : std::vector<double>{};
  const SamplingFlag flag = sampling_flag(spec);
  if (vm["jobs"].as<int>() < 1 || vm["jobs"].as<int>() > 64)
    throw InputError("--jobs", "must be an integer in 1..64");

  if (vm.count("validate")) {
    ValidationOptions o;
    o.controllers = controllers;
    o.tbetas = tbetas;
    o.samples = vm["samples"].as<int>();
    if (o.samples < 0) throw InputError("--samples", "must be >= 0");
    o.seed = vm.count("seed") ? vm["seed"].as<unsigned>() : spec.analysis.seed;
    o.use_analysis = !vm.count("no-analysis");
    o.saturate = !vm.count("no-saturation");
    if (vm.count("budget")) o.analysis_budget = vm["budget"].as<long>();
    const ValidationReport report = validate(spec, o);
    std::cout << format_validation(report, spec);
    if (flag.level != "ok") std::cerr << "note: " << flag.message << "\n";
    if (vm.count("json")) write_file_atomic(vm["json"].as<std::string>(), validation_json(report).dump(2) + "\n");
    return report.exit_code();
  }

  std::vector<SimulationCase> cases = table_cases(spec, controllers, payloads, tbetas);
  if (vm.count("interpolate-feedforward"))
    for (SimulationCase& c : cases) c.interpolate_feedforward = true;
  if (vm.count("no-saturation"))
    for (SimulationCase& c : cases) c.saturate = false;
  if (vm.count("csv") && cases.size() != 1)
    throw InputError("--csv", "needs exactly one run; " + std::to_string(cases.size()) +
                     " selected (narrow with --controller, --payload, --tbeta)");
  std::vector<RunResult> runs;
  std::string csv;
  if (vm.count("csv")) {
    CsvRecorder recorder(spec.dof());
    runs.push_back(simulate(spec, cases.front(), &recorder));
    csv = recorder.text();
  } else {
    runs = simulate_all(spec, cases, vm["jobs"].as<int>());
  }

  std::cout << "cdcsynth simulate " << spec_path << "   " << spec.dof() << " joints, "
            << runs.size() << " runs\n"
            << "plant: the spec's true_plant point + payload; model: the spec's robot, no payload\n"
            << "T_alpha = " << format_duration(spec.sampling.talpha) << ", RK4 step "
            << format_duration(spec.sampling.talpha / spec.sampling.substeps) << ", T_gamma = "
            << format_duration(spec.ctm.tgamma) << " (ctm timing: " << spec.ctm.timing << "), gamma = "
            << spec.gains.gamma << " rad/s, Delta = " << spec.gains.delta << " rad/s\n"
            << "metrics over t = k T_alpha, k = 0..K; sums over the joints of per-joint max |.| and rms\n\n";
  print_table(runs, spec.gains.gamma);
  std::cout << (flag.level == "ok" ? "" : "FLAG: ") << flag.message << "\n";
  warn_torque_limits(spec, runs);

  if (vm.count("csv")) write_file_atomic(vm["csv"].as<std::string>(), csv);
  if (vm.count("json"))
    write_file_atomic(vm["json"].as<std::string>(), runs_json(spec, spec_path, runs, flag).dump(2) + "\n");
  if (vm.count("table2-md")) {
    TableReference ref;
    if (vm.count("reference")) ref = load_table_reference(vm["reference"].as<std::string>());
    const std::string title = vm.count("title") ? vm["title"].as<std::string>() : spec.name;
    write_file_atomic(vm["table2-md"].as<std::string>(),
                      table2_markdown(runs, vm.count("reference") ? &ref : nullptr, title));
  }
  return 0;
}

const Registration reg({"simulate", "closed-loop multi-rate simulation: Table II, time series, "
                        "validation of the analysis", &run, 40});

}  // namespace
}  // namespace cdcsynth::cli
