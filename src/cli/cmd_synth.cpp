// cdcsynth synth: gain synthesis (issue 6). This file parses options, plugs the simulation
// into the synthesis (the analysis layer does not depend on the simulation) and prints;
// src/analysis/synthesis*.cpp computes.
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "cdcsynth/studies/synthesis.hpp"
#include "cdcsynth/report/printouts.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "command.hpp"

namespace cdcsynth::cli {
namespace {

std::vector<std::string> split(const std::string& text, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

Gain gain_named(const std::string& name, const std::string& option) {
  for (int i = 0; i < kGainCount; ++i)
    if (name == to_string(static_cast<Gain>(i))) return static_cast<Gain>(i);
  throw InputError(option, "'" + name + "' is not one of kv, kp, ks, ko, gamma, delta");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run_synth(const std::vector<std::string>& args) {
  po::options_description opts("Options");
  opts.add_options()
    ("vary", po::value<std::string>()->default_value("ko,ks,gamma,delta"), "gains to move: any of kv,kp,ks,ko,gamma,delta (kv, kp: one value for every joint)")
    ("objective", po::value<std::string>()->default_value("bound"), "bound (smallest guaranteed ||x - x_d||) | torque (smallest simulated peak torque) | ko (smallest k_o)")
    ("lemma", po::value<std::string>()->default_value("split"), "neighbourhood of the bounds: tight | split | paper")
    ("result", po::value<std::string>()->default_value(result_keys(",")), "results that may certify")
    ("tbeta", po::value<std::string>(), "feedforward period(s) to certify, e.g. 50ms or 10ms,50ms (default: the spec's)")
    ("margin", po::value<double>()->default_value(1.0), "sampled-data margin: (k_s + k_o/Delta) T_alpha <= this")
    ("ko-factor", po::value<double>()->default_value(1.01), "k_o = this x its sampled lower side (> 1)")
    ("range", po::value<std::vector<std::string>>()->composing(), "NAME=LO:HI search range of a gain (repeatable), e.g. gamma=0.01:2")
    ("payload", po::value<std::string>(), "override the payload range, kg, MIN:MAX (also written by --write-spec)")
    ("search-budget", po::value<long>()->default_value(1500), "evaluations per bound inside the search (>= 100)")
    ("budget", po::value<long>(), "evaluations per bound of the final verification (default: the spec's)")
    ("evaluations", po::value<long>(), "COBYLA evaluations (default 15 per outer gain + 10)")
    ("digits", po::value<long>()->default_value(5), "significant digits of the reported gains (0: unrounded)")
    ("no-simulation", "skip the torque limits (no corner simulations)")
    ("tol", po::value<double>()->default_value(0.01), "certified bounds of the verification: stop when upper <= (1 + tol) lower (M, M_inf below 1: also 1 - upper >= (1 - lower)/(1 + tol))")
    ("certify-budget", po::value<long>(), "certified bounds: boxes per bound at most (default 40000)")
    ("certify-seconds", po::value<double>(), "certified bounds: wall seconds per bound at most (default: no limit)")
    ("no-certify", "verify with sampled lower bounds only (faster); then nothing is called certified")
    ("threads", po::value<long>()->default_value(2), "worker threads")
    ("json", po::value<std::string>(), "write every number to this JSON file")
    ("markdown", po::value<std::string>(), "write a Markdown report to this file")
    ("write-spec", po::value<std::string>(), "write the spec with the synthesized gains to this YAML file")
    ("per-joint-gains", "after the scalar search, move K_v and K_p per joint (needs kv or kp in --vary)")
    ("no-nominal", "when no set is found, skip the bounds at the nominal point (which say what no gains can do)")
    ("quiet", "no progress on stderr");
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("synth", "SPEC [--vary ko,ks,gamma,delta[,kv,kp]] [--objective bound|torque|ko] [--lemma split] "
                     "[--tbeta 50ms] [--margin 1] [--json FILE] [--markdown FILE] [--write-spec OUT.yaml]",
                     opts, args, vm, &spec_path))
    return 0;
  for (const char* opt : {"json", "markdown", "write-spec"})
    if (vm.count(opt)) check_output_file(std::string("--") + opt, vm[opt].as<std::string>());
  Spec spec = load_spec(spec_path);
  SynthesisOptions o;
  o.vary.fill(false);
  for (const std::string& name : split(vm["vary"].as<std::string>())) o.vary[static_cast<int>(gain_named(name, "--vary"))] = true;
  o.per_joint = vm.count("per-joint-gains") > 0;
  o.nominal = !vm.count("no-nominal");
  o.objective = parse_objective(vm["objective"].as<std::string>());
  o.variant = parse_variant(vm["lemma"].as<std::string>());
  o.results.clear();
  for (const std::string& key : split(vm["result"].as<std::string>())) o.results.push_back(parse_result(key, "--result"));
  if (vm.count("tbeta"))
    for (const std::string& t : split(vm["tbeta"].as<std::string>())) o.tbeta.push_back(duration_option("--tbeta", t));
  o.margin = vm["margin"].as<double>();
  if (!(o.margin > 0)) throw InputError("--margin", "must be > 0");
  o.ko_factor = vm["ko-factor"].as<double>();
  if (!(o.ko_factor > 1)) throw InputError("--ko-factor", "must be > 1 (k_o must exceed its lower side strictly)");
  if (vm.count("range"))
    for (const std::string& item : vm["range"].as<std::vector<std::string>>()) {
      const auto eq = item.find('='), colon = item.find(':');
      if (eq == std::string::npos || colon == std::string::npos || colon < eq)
        throw InputError("--range", "'" + item + "' is not NAME=LO:HI, e.g. gamma=0.01:2");
      const auto lo = parse_real(item.substr(eq + 1, colon - eq - 1)), hi = parse_real(item.substr(colon + 1));
      if (!lo || !hi) throw InputError("--range", "'" + item + "': LO and HI must be numbers");
      o.range[static_cast<int>(gain_named(item.substr(0, eq), "--range"))] = {*lo, *hi};
    }
  if (vm.count("payload")) {
    const std::string text = vm["payload"].as<std::string>();
    const auto colon = text.find(':');
    const auto lo = parse_real(text.substr(0, colon));
    const auto hi = colon == std::string::npos ? lo : parse_real(text.substr(colon + 1));
    if (!lo || !hi || *lo < 0 || *hi < *lo) throw InputError("--payload", "'" + text + "' is not MIN:MAX in kg with 0 <= MIN <= MAX");
    spec.uncertainty.payload_min = *lo, spec.uncertainty.payload_max = *hi;
  }
  o.search_budget = ranged_option(vm, "search-budget", 100, limits::kMaxBudget);
  if (vm.count("budget")) o.final_budget = ranged_option(vm, "budget", 100, limits::kMaxBudget);
  if (vm.count("evaluations")) o.local_evaluations = static_cast<int>(ranged_option(vm, "evaluations", 1, 100000));
  o.round_digits = static_cast<int>(ranged_option(vm, "digits", 0, 17));
  o.threads = static_cast<int>(ranged_option(vm, "threads", 1, limits::kMaxThreads));
  o.simulate = !vm.count("no-simulation");
  o.certify = !vm.count("no-certify");
  o.certify_options.tol = vm["tol"].as<double>();
  if (!(o.certify_options.tol > 0 && o.certify_options.tol < 1)) throw InputError("--tol", "must be in (0, 1), e.g. 0.01 for 1 %");
  if (vm.count("certify-budget")) o.certify_options.max_boxes = ranged_option(vm, "certify-budget", 1, limits::kMaxBudget);
  if (vm.count("certify-seconds")) {
    const double sec = vm["certify-seconds"].as<double>();
    if (!(sec > 0)) throw InputError("--certify-seconds", "must be > 0 s");
    o.certify_options.max_seconds = sec;
  }
  if (!o.simulate && o.objective == SynthObjective::Torque) throw InputError("--no-simulation", "the torque objective needs the simulation");
  if (!vm.count("quiet")) o.progress = [](const std::string& line) { std::cerr << line << "\n"; };

  const SynthesisResult r = synthesize(spec, o);
  std::cout << format_synthesis(r);
  std::string command = "cdcsynth synth";
  for (const std::string& a : args) command += " " + a;
  if (vm.count("json")) write_file_atomic(vm["json"].as<std::string>(), synthesis_json(r));
  if (vm.count("markdown")) write_file_atomic(vm["markdown"].as<std::string>(), synthesis_markdown(r, command));
  if (vm.count("write-spec")) {
    const std::string out = vm["write-spec"].as<std::string>();
    if (!r.feasible) {
      std::cerr << "synth: no spec written to " << out << ": nothing feasible was found\n";
    } else {
      const std::vector<double> tbeta = o.tbeta.empty() ? spec.sampling.tbeta : o.tbeta;
      const ResultInfo& info = result_info(*r.result);  // feasible: a result was chosen
      const std::string bounds = std::string(to_string(info.n_bound)) + ", " + to_string(info.m_bound);
      const std::string header = "Written by `" + command + "`:\ngains synthesized (objective " + to_string(o.objective) +
                                 "), " + (r.certified ? "certified by " : "NOT certified (sampled lower bounds only) by ") +
                                 r.result_label() + " (" + to_string(o.variant) + ")" +
                                 (r.certified ? " with proven upper bounds of " + bounds : "") + "; every other line as in " +
                                 spec_path + ".";
      write_file_atomic(out, spec_with_gains(read_text(spec_path), spec_path, out, spec, r.gains, tbeta, header));
      std::cerr << "synth: wrote " << out << " (check it: cdcsynth check " << out << ")\n";
    }
  }
  return r.feasible ? 0 : 1;
}

const Registration reg({"synth", "find gains that Theorem 1/2 or Corollary 1/2 certify, under the sampled-data margin and torque limits",
                        &run_synth, 35});

}  // namespace
}  // namespace cdcsynth::cli
