// cdcsynth report: the analysis and the simulation of a spec as Markdown + JSON + SVG
// (the work is in report/report.hpp; this file parses, reads the clock and prints).
#include <ctime>
#include <filesystem>
#include <iostream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/report/report.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "cdcsynth/io/sha256.hpp"
#include "command.hpp"

namespace cdcsynth::cli {
namespace {

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

int run(const std::vector<std::string>& args) {
  po::options_description opts("Options");
  opts.add_options()
    ("out,o", po::value<std::string>(), "output folder (default: report-<spec name>)")
    ("budget", po::value<long>(), "evaluations per bound (default: the spec's analysis.budget)")
    ("seed", po::value<long>(), "seed of the bounds' sampling (default: the spec's analysis.seed)")
    ("threads", po::value<long>()->default_value(2), "threads for the bounds")
    ("sweep", po::value<std::string>(), "a finished sweep folder (cdcsynth sweep --out) to summarise in the report")
    ("no-plots", "skip the SVG plots");
  add_certify_options(opts);  // the conclusion rests on proven upper bounds, as check's
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("report", "SPEC --out DIR [--budget N] [--seed S] [--sweep DIR]", opts, args, vm, &spec_path))
    return 0;
  const Spec spec = load_spec(spec_path);
  ReportOptions o;
  if (vm.count("budget")) o.budget = ranged_option(vm, "budget", 100, limits::kMaxBudget);
  if (vm.count("seed")) o.seed = seed_option(vm);
  o.threads = static_cast<int>(ranged_option(vm, "threads", 1, limits::kMaxThreads));
  o.certify = apply_certify_options(vm, o.certify_options);
  o.command_line = "cdcsynth report";
  for (const std::string& a : args) o.command_line += " " + a;
  o.date = utc_now();
  o.spec_sha256 = sha256_file(spec_path);
  o.plots = !vm.count("no-plots");
  const std::string dir = vm.count("out") ? vm["out"].as<std::string>() : "report-" + spec.name;
  // Everything that can be refused is refused before any work or any folder is made.
  check_output_folder("--out", dir);
  if (vm.count("sweep")) {
    o.sweep_dir = vm["sweep"].as<std::string>();
    check_sweep_for_report(o.sweep_dir, o.spec_sha256);
  }
  std::filesystem::create_directories(dir);
  if (vm.count("sweep")) o.sweep_link = std::filesystem::relative(o.sweep_dir, dir).string();
  write_report(spec, o, dir);
  std::cout << "wrote " << dir << "/report.md, report.json" << (o.plots ? " and the SVG plots" : "") << "\n";
  return 0;
}

const Registration reg({"report", "Markdown + JSON + SVG report: analysis, simulation, errata, conclusion", &run, 50});

}  // namespace
}  // namespace cdcsynth::cli
