// cdcsynth simulate: closed-loop multi-rate simulation of the spec's controllers (Table II),
// one run's time series (--csv), or validation of the analysis' claims (--validate).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/sim/recorder.hpp"
#include "cdcsynth/report/printouts.hpp"
#include "cdcsynth/report/table2.hpp"
#include "cdcsynth/studies/validation.hpp"
#include "cdcsynth/report/progress.hpp"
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

int run(const std::vector<std::string>& args) {
  po::options_description opts("Options");
  opts.add_options()
    ("controller", po::value<std::string>(), ("controllers to run, comma-separated: " + controller_name_list() +
     " (default: the spec's)").c_str())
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
    ("jobs", po::value<long>()->default_value(2), "runs simulated at once (threads; with --validate also the bounds)")
    ("validate", "run the proposed controllers over the uncertainty set and compare with the analysis")
    ("samples", po::value<long>()->default_value(200), "with --validate: random points of the set")
    ("seed", po::value<long>(), "with --validate: random seed (default: the spec's analysis.seed)")
    ("budget", po::value<long>(), "with --validate: evaluations per bound of the analysis that says "
     "which claims are certified (default: the spec's analysis.budget)")
    ("no-analysis", "with --validate: skip the analysis (no claim counts as certified)");
  add_gain_options(opts);  // the same overrides as analyze and check
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("simulate", "SPEC [--controller NAME] [--payload KG] [--tbeta T] [--csv FILE] "
                     "[--json FILE] [--validate [--samples N]]", opts, args, vm, &spec_path))
    return 0;
  for (const char* o : {"csv", "json", "table2-md"})
    if (vm.count(o)) check_output_file(std::string("--") + o, vm[o].as<std::string>());
  Spec spec = load_spec(spec_path);
  apply_gain_options(vm, spec.dof(), spec.gains);
  const std::vector<std::string> controllers =
      vm.count("controller") ? split_names(vm["controller"].as<std::string>()) : std::vector<std::string>{};
  for (const std::string& name : controllers)
    if (name.rfind("exported:", 0) == 0) {  // the C code of `cdcsynth export` in the loop (cmd_export.cpp)
      if (controllers.size() != 1 || vm.count("validate") || vm.count("csv") || vm.count("json") || vm.count("table2-md"))
        throw InputError("--controller", "exported:DIR runs alone, without --validate, --csv, --json, --table2-md: "
                         "it is compared with the built-in controller it was exported from");
      for (const char* o : {"ko", "ks", "gamma", "delta", "kv", "kp", "tbeta", "interpolate-feedforward"})
        if (vm.count(o))
          throw InputError(std::string("--") + o, "exported:DIR has its gains and T_beta built in (held, not "
                           "interpolated); export again to change them");
      return simulate_exported(spec, name.substr(9),
                               vm.count("payload") ? list_option("--payload", vm["payload"].as<std::string>())
                                                   : std::vector<double>{},
                               !vm.count("no-saturation"), static_cast<int>(ranged_option(vm, "jobs", 1, 64)));
    }
  for (const std::string& name : controllers) controller_info(name);  // InputError for an unknown name
  std::vector<double> payloads;
  if (vm.count("payload")) payloads = list_option("--payload", vm["payload"].as<std::string>());
  for (double m : payloads)
    if (!(m >= 0)) throw InputError("--payload", "payloads must be >= 0 kg");
  const std::vector<double> tbetas =
      vm.count("tbeta") ? tbeta_list(vm["tbeta"].as<std::string>()) : std::vector<double>{};
  const SamplingFlag flag = sampling_flag(spec.gains, spec.sampling.talpha);
  const int jobs = static_cast<int>(ranged_option(vm, "jobs", 1, 64));

  if (vm.count("validate")) {
    ValidationOptions o;
    o.controllers = controllers;
    o.tbetas = tbetas;
    o.samples = static_cast<int>(ranged_option(vm, "samples", 0, limits::kMaxSamples));
    o.seed = vm.count("seed") ? seed_option(vm) : spec.analysis.seed;
    o.use_analysis = !vm.count("no-analysis");
    o.saturate = !vm.count("no-saturation");
    if (vm.count("budget")) o.analysis_budget = ranged_option(vm, "budget", 100, limits::kMaxBudget);
    o.threads = jobs;
    // Progress on stderr once the runs take longer than 5 s (the analysis before them is not
    // counted); the printer starts with the first finished run, when the total is known.
    LazyProgress progress(std::cerr, "simulate --validate", "runs");
    o.progress = progress.callback();
    const ValidationReport report = validate(spec, o);
    progress.stop();  // its last line before the report
    std::cout << format_validation(report, spec);
    if (flag.level != "ok") std::cerr << "note: " << flag.message << "\n";
    if (vm.count("json")) write_file_atomic(vm["json"].as<std::string>(), validation_json(report).dump(2) + "\n");
    return report.exit_code();
  }

  std::vector<SimulationCase> cases = table_cases(run_inputs(spec), controllers, payloads, tbetas);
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
    {
      TickProgress progress(std::cerr, "simulate", run_ticks(spec));
      ProgressObserver observer(progress, &recorder);
      runs.push_back(simulate(run_inputs(spec), cases.front(), &observer));
    }
    csv = recorder.text();
  } else {
    runs = simulate_with_progress(spec, cases, jobs, std::cerr);  // silent unless it takes > 5 s
  }

  std::cout << "cdcsynth simulate " << spec_path << "   " << spec.dof() << " joints, "
            << runs.size() << " runs\n"
            << "plant: the spec's true_plant point + payload; model: the spec's robot, no payload\n"
            << "T_alpha = " << format_duration(spec.sampling.talpha) << ", RK4 step "
            << format_duration(spec.sampling.talpha / spec.sampling.substeps) << ", T_gamma = "
            << format_duration(spec.ctm.tgamma) << " (ctm timing: " << spec.ctm.timing << "), gamma = "
            << spec.gains.gamma << " rad/s, Delta = " << spec.gains.delta << " rad/s\n"
            << "metrics over t = k T_alpha, k = 0..K; sums over the joints of per-joint max |.| and rms\n\n";
  std::cout << simulation_table_text(runs, spec.gains.gamma);
  std::cout << (flag.level == "ok" ? "" : "FLAG: ") << flag.message << "\n";
  for (const std::string& w : torque_limit_warnings(spec, runs)) std::cerr << "warning: " << w << "\n";

  if (vm.count("csv")) write_file_atomic(vm["csv"].as<std::string>(), csv);
  if (vm.count("json"))
    write_file_atomic(vm["json"].as<std::string>(), simulation_json(spec, runs, flag).dump(2) + "\n");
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
