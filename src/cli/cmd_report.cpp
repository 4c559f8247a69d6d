// cdcsynth report: the analysis and the simulation of a spec as Markdown + JSON + SVG
// (the work is in report/report.hpp; this file parses, reads the clock and prints).
#include <ctime>
#include <filesystem>
#include <iostream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/report/report.hpp"
#include "cdcsynth/report/sha256.hpp"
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
    ("seed", po::value<unsigned>(), "seed of the bounds' sampling (default: the spec's analysis.seed)")
    ("threads", po::value<int>()->default_value(2), "threads for the bounds")
    ("sweep", po::value<std::string>(), "a finished sweep folder (cdcsynth sweep --out) to summarise in the report")
    ("no-plots", "skip the SVG plots");
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("report", "SPEC --out DIR [--budget N] [--seed S] [--sweep DIR]", opts, args, vm, &spec_path))
    return 0;
  const Spec spec = load_spec(spec_path);
  ReportOptions o;
  if (vm.count("budget")) o.budget = vm["budget"].as<long>();
  if (vm.count("seed")) o.seed = vm["seed"].as<unsigned>();
  o.threads = vm["threads"].as<int>();
  if (o.threads < 1) throw InputError("--threads", "must be at least 1");
  o.command_line = "cdcsynth report";
  for (const std::string& a : args) o.command_line += " " + a;
  o.date = utc_now();
  o.spec_sha256 = sha256_file(spec_path);
  o.plots = !vm.count("no-plots");
  const std::string dir = vm.count("out") ? vm["out"].as<std::string>() : "report-" + spec.name;
  if (vm.count("sweep")) {
    o.sweep_dir = vm["sweep"].as<std::string>();
    std::filesystem::create_directories(dir);
    o.sweep_link = std::filesystem::relative(o.sweep_dir, dir).string();
  }
  write_report(spec, o, dir);
  std::cout << "wrote " << dir << "/report.md, report.json" << (o.plots ? " and the SVG plots" : "") << "\n";
  return 0;
}

const Registration reg({"report", "Markdown + JSON + SVG report: analysis, simulation, errata, conclusion", &run, 50});

}  // namespace
}  // namespace cdcsynth::cli
