// cdcsynth export: the proposed controller as a self-contained C99 library (issue 14).
// Computes nothing itself: check's verdict from the analysis, the code from codegen.
#include <iostream>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/codegen/export.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/report/export_text.hpp"
#include "cdcsynth/sim/exported.hpp"
#include "command.hpp"

namespace cdcsynth::cli {

int simulate_exported(const Spec& spec, const std::string& dir, const std::vector<double>& payloads,
                      bool saturate, int jobs) {
  const ExportedInfo info = read_exported(dir);
  std::vector<SimulationCase> builtin, exported;
  for (double m : payloads.empty() ? spec.payloads : payloads) {
    if (!(m >= 0)) throw InputError("--payload", "payloads must be >= 0 kg");
    SimulationCase c;
    c.controller = info.controller;
    c.payload_kg = m;
    c.tbeta_s = info.tbeta;
    c.relative = spec.true_plant.relative;
    c.saturate = saturate;
    builtin.push_back(c);
    c.exported_dir = dir;
    exported.push_back(c);
  }
  const RunInputs run = run_inputs(spec);
  const std::vector<RunResult> a = simulate_all(run, builtin, jobs), b = simulate_all(run, exported, jobs);
  std::cout << exported_comparison_text(info, a, b, spec.gains.gamma);
  return 0;
}

namespace {

// check's verdict for the exported controller's family: Theorem 1 / Corollary 1 certify
// theorem1, Theorem 2 / Corollary 2 certify theorem2 (at the exported T_beta).
void certify(const Spec& spec, const po::variables_map& vm, ExportOptions& o) {
  if (vm.count("no-certify")) {
    o.certification = "--no-certify: nothing was checked";
    return;
  }
  AnalysisOptions a;
  a.tbeta = {o.tbeta ? *o.tbeta : spec.sampling.tbeta.front()};
  a.certify = true;
  if (vm.count("budget")) a.budget = ranged_option(vm, "budget", 100, limits::kMaxBudget);
  a.threads = static_cast<int>(ranged_option(vm, "jobs", 1, limits::kMaxThreads));
  const CheckOutcome out = check_outcome(run_analysis(run_inputs(spec), a));
  const ControllerInfo& exported = controller_info(o.controller);
  for (size_t i = 0; i < out.certified_by.size(); ++i)
    if (certifies(out.certified_results[i], exported)) o.certified_by.push_back(out.certified_by[i]);
  o.certified = out.proven && !o.certified_by.empty();
  std::string family;  // "Theorem 1 or Corollary 1": the results that certify the exported controller
  for (const ResultInfo& r : result_infos())
    if (certifies(r.result, exported)) family += (family.empty() ? "" : " or ") + std::string(r.name);
  if (!o.certified)
    o.certification = "no " + family + " condition holds with proven bounds" +
                      (out.nearest_fix.empty() ? std::string() : "; nearest fix: " + out.nearest_fix);
}

int run(const std::vector<std::string>& args) {
  po::options_description opts("Options");
  opts.add_options()
    ("out", po::value<std::string>(), "the folder to write cdc_controller.h/.c and README.md into (required)")
    ("controller", po::value<std::string>()->default_value(controller_info(ControllerKind::Theorem1).name), "theorem1 or theorem2; theorem1-combined or "
     "theorem2-combined with --feedforward online (the model at the measurement every tick)")
    ("scalar", po::value<std::string>()->default_value("double"), "the C scalar type: double, float, or fixed (int32_t in one Q format chosen from the ranges, saturating)")
    ("feedforward", po::value<std::string>()->default_value("table"), "table: (30)-(31) at every T_beta sample "
     "as a const table; online: computed at each latch by generated robot-specialised dynamics (cdc_dynamics.c)")
    ("tbeta", po::value<std::string>(), "the feedforward period T_beta (default: the spec's first)")
    ("force", "write into a folder holding other files, and export gains that check does not certify")
    ("no-certify", "skip check (then the gains count as not certified: needs --force)")
    ("budget", po::value<long>(), "check: evaluations per sampled bound (default: the spec's analysis.budget)")
    ("jobs", po::value<long>()->default_value(2), "check: threads");
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("export", "SPEC --out DIR [--controller theorem1|theorem2|theorem1-combined|theorem2-combined] "
                     "[--scalar double|float|fixed] [--feedforward table|online] "
                     "[--tbeta T] [--force] [--no-certify]", opts, args, vm, &spec_path))
    return 0;
  if (!vm.count("out")) throw InputError("--out", "export needs an output folder: --out DIR");
  const std::string dir = vm["out"].as<std::string>();
  const bool force = vm.count("force") > 0;
  check_export_folder(dir, force);
  const std::string ff = vm["feedforward"].as<std::string>();
  if (ff != "table" && ff != "online")
    throw InputError("--feedforward", "'" + ff + "' is not a feedforward; allowed: table, online");
  const Spec spec = load_spec(spec_path);
  ExportOptions o;
  o.controller = vm["controller"].as<std::string>();
  o.scalar = parse_scalar(vm["scalar"].as<std::string>());
  o.online = ff == "online";
  if (vm.count("tbeta")) o.tbeta = duration_option("--tbeta", vm["tbeta"].as<std::string>());
  generate_export(run_inputs(spec), o);  // every input error before the (slow) check
  certify(spec, vm, o);
  if (!o.certified && !force)
    throw InputError(spec.path, 0, "gains", o.controller + " is not certified (" + o.certification +
                     "); add --force to export it anyway (its README then says so in its first line)");
  const GeneratedExport g = generate_export(run_inputs(spec), o);
  write_export(g, dir, force);
  const OpCount fb = g.costs.feedback_total(), d = g.costs.desired;
  std::cout << "cdcsynth export " << spec_path << ": " << o.controller << ", " << scalar_name(o.scalar) << ", "
            << g.dof << " joints, T_alpha = " << format_duration(g.talpha) << ", T_beta = "
            << format_duration(g.tbeta) << "\n"
            << (o.certified ? "gains certified by check\n" : "gains NOT CERTIFIED (" + o.certification + ")\n")
            << "wrote " << dir << "/{cdc_controller.h, cdc_controller.c, " << (o.online ? "cdc_dynamics.c, " : "")
            << "README.md}\n"
            << (o.online ? "feedforward online: no table\n"
                         : "feedforward table: " + std::to_string(g.table_rows) + " rows, " +
                               std::to_string(g.table_bytes) + " bytes\n")
            << "cdc_step: feedback " << fb.mul << " mul, " << fb.add << " add, " << fb.div << " div, " << fb.sqrt
            << " sqrt; q_d(t) " << d.mul << " mul, " << d.add << " add, " << d.div << " div; cdc_latch: " << g.costs.latch.mul
            << " mul, " << g.costs.latch.add << " add, " << g.costs.latch.div << " div, " << g.costs.latch.sqrt << " sqrt"
            << (o.online ? ", " + std::to_string(g.costs.latch_sin_cos) + " sin/cos (q_d(t_j), the RNEA (" +
                               std::to_string(g.costs.rnea.mul) + " mul, " + std::to_string(g.costs.rnea.add) +
                               " add) and the CRBA (" + std::to_string(g.costs.crba.mul) + " mul, " +
                               std::to_string(g.costs.crba.add) + " add))\n"
                         : std::string(" (a table row copied)\n"));
  return 0;
}

const Registration reg({"export", "the proposed controller as embedded C99 code (cdc_controller.h/.c)", &run, 45});

}  // namespace
}  // namespace cdcsynth::cli
