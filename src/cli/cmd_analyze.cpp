// cdcsynth analyze / check: the formal analysis of issue 3 (lemma constants, disturbance
// bounds, gain conditions). This file parses options and prints; src/analysis computes.
#include <iostream>
#include <memory>
#include <sstream>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/report/printouts.hpp"
#include "cdcsynth/report/progress.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"
#include "command.hpp"

namespace cdcsynth::cli {
namespace {

void add_common_options(po::options_description& opts) {
  opts.add_options()
    ("tbeta", po::value<std::string>(), "feedforward period(s), e.g. 10ms or 10ms,50ms (default: the spec's)")
    ("lemma", po::value<std::string>()->default_value("all"), "paper | tight | split | all")
    ("seed", po::value<long>(), "seed of the quasi-random sampling (default: the spec's)")
    ("budget", po::value<long>(), "evaluations per bound (default: the spec's, >= 100)")
    ("kappa", po::value<double>(), "fix kappa of (8), 1/s, in (0, decay rate) (default: minimise epsilon)")
    ("payload", po::value<std::string>(), "override the payload range, kg, MIN:MAX (e.g. 0:0.5)")
    ("threads", po::value<long>()->default_value(2), "worker threads for the bounds")
    ("json", po::value<std::string>(), "also write every number to this JSON file")
    ("summary", "print only the verdicts, the bounds and the nearest fix (a few lines)")
    ("no-nominal", "when not certified, skip the bounds at the nominal point (which say whether any k_o, k_s could certify)");
  add_certify_options(opts);
  add_gain_options(opts);
}

// Applies the overrides to the spec and collects the options; no computation here.
AnalysisOptions apply_options(const po::variables_map& vm, Spec& spec) {
  apply_gain_options(vm, spec.dof(), spec.gains);
  if (vm.count("payload")) {
    const std::string text = vm["payload"].as<std::string>();
    const auto colon = text.find(':');
    const auto lo = parse_real(text.substr(0, colon));
    const auto hi = colon == std::string::npos ? lo : parse_real(text.substr(colon + 1));
    if (!lo || !hi) throw InputError("--payload", "'" + text + "' is not MIN:MAX in kg, e.g. 0:0.5");
    spec.uncertainty.payload_min = *lo, spec.uncertainty.payload_max = *hi;
  }
  AnalysisOptions opt;
  if (vm.count("tbeta")) {
    std::stringstream ss(vm["tbeta"].as<std::string>());
    for (std::string item; std::getline(ss, item, ',');) opt.tbeta.push_back(duration_option("--tbeta", item));
  }
  const std::string lemma = vm["lemma"].as<std::string>();
  if (lemma != "all") opt.variants = {parse_variant(lemma)};
  if (vm.count("seed")) opt.seed = seed_option(vm);
  if (vm.count("budget")) opt.budget = ranged_option(vm, "budget", 100, limits::kMaxBudget);
  if (vm.count("kappa")) opt.kappa = vm["kappa"].as<double>();
  opt.threads = static_cast<int>(ranged_option(vm, "threads", 1, limits::kMaxThreads));
  opt.certify = apply_certify_options(vm, opt.certify_options);  // analyze and check prove upper bounds by default
  return opt;
}

int run_common(const std::string& command, const std::vector<std::string>& args) {
  po::options_description opts("Options");
  add_common_options(opts);
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options(command, "SPEC [--tbeta 10ms] [--lemma paper|tight|split|all] [overrides] [--json FILE]",
                     opts, args, vm, &spec_path))
    return 0;
  if (vm.count("json")) check_output_file("--json", vm["json"].as<std::string>());
  Spec spec = load_spec(spec_path);
  AnalysisOptions opt = apply_options(vm, spec);
  // Progress on stderr once the bounds take longer than 5 s (Ctrl-C stops at once).
  LazyProgress progress(std::cerr, command, opt.certify ? "bounds, sampled then certified" : "bounds, sampled");
  opt.progress = progress.callback();
  AnalysisResult result = run_analysis(run_inputs(spec), opt);
  progress.stop();  // its last line before the printout
  {
    // Not certified: is it the robot at this gamma and T_beta, or the uncertainty? (nominal.hpp)
    const CheckOutcome first = check_outcome(result);
    opt.progress = nullptr;  // the nominal runs print no progress of their own
    if (!(first.certified && first.proven) && !vm.count("no-nominal"))
      result.nominal = std::make_shared<const NominalCheck>(nominal_check(run_inputs(spec), opt));
  }
  if (vm.count("summary")) {
    std::cout << format_analysis_summary(result, command);
    if (vm.count("json")) write_file_atomic(vm["json"].as<std::string>(), analysis_json(result));
    const CheckOutcome outcome = check_outcome(result);
    return command == "check" && !(outcome.certified && outcome.proven) ? 1 : 0;
  }
  std::cout << format_analysis(result, command);
  if (!spec.robot.load_notes.empty()) {  // what the URDF loader merged (docs/spec.md)
    std::cout << "\nrobot: as loaded from the URDF:\n";
    for (const std::string& n : spec.robot.load_notes) std::cout << "  " << n << "\n";
  }
  const CheckOutcome outcome = check_outcome(result);
  if (vm.count("json")) write_file_atomic(vm["json"].as<std::string>(), analysis_json(result));
  if (command != "check") return 0;
  if (outcome.certified && outcome.proven) {
    std::cout << "\nCERTIFIED (with proven upper bounds of N, M, N_inf, M_inf) by:\n";
    for (const std::string& s : outcome.certified_by) std::cout << "  " << s << "\n";
    return 0;
  }
  std::cout << "\nNOT CERTIFIED.";
  if (!outcome.plausible.empty()) std::cout << " " << outcome.plausible << ".";
  std::cout << "\nNearest fix: " << outcome.nearest_fix << "\n";
  return 1;
}

int run_analyze(const std::vector<std::string>& args) { return run_common("analyze", args); }
int run_check(const std::vector<std::string>& args) { return run_common("check", args); }

const Registration analyze_reg({"analyze", "lemma constants, disturbance bounds N, M, N_inf, M_inf and k_o ranges",
                                &run_analyze, 20});
const Registration check_reg({"check", "is a gain set certified by Theorem 1/2 or Corollary 1/2? (exit 0 yes, 1 no)",
                              &run_check, 30});

}  // namespace
}  // namespace cdcsynth::cli
