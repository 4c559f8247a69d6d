// cdcsynth sweep: bounds, k_o conditions and simulated tracking against T_beta, resumable
// and splittable into shards (the work is in studies/sweep.hpp, the tables and plots in
// report/sweep.hpp; this file parses, runs, then draws and prints).
#include <iostream>
#include <sstream>
#include <thread>
#include <unistd.h>

#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/io/sha256.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "command.hpp"

namespace cdcsynth::cli {
namespace {

std::vector<std::string> names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

bool proposed(const std::string& name) { return !controller_info(name).ctm; }

int run(const std::vector<std::string>& args) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  po::options_description opts("Options");
  opts.add_options()
    ("tbeta", po::value<std::string>()->default_value("5ms:100ms:5ms"),
     "T_beta points: FIRST:LAST:STEP (LAST included) or a list 10ms,50ms")
    ("payload", po::value<std::string>(), "payloads to simulate at each point, kg, comma-separated (default: the spec's)")
    ("controller", po::value<std::string>(), ("proposed controllers to simulate: " + controller_name_list(true) +
     " (default: the spec's proposed controllers)").c_str())
    ("budget", po::value<long>(), "evaluations per bound and point (default: the spec's analysis.budget)")
    ("seed", po::value<long>(), "seed of the bounds' sampling (default: the spec's analysis.seed)")
    ("jobs,j", po::value<long>()->default_value(static_cast<long>(cores)), "points computed at once (worker processes)")
    ("out,o", po::value<std::string>(), "output folder (default: sweep-<spec name>)")
    ("resume", "keep the points already in --out and compute the rest")
    ("force", "replace what --out holds, even another sweep")
    ("shard", po::value<std::string>(), "K/N: compute only the K-th of N interleaved parts (then cdcsynth merge)")
    ("no-plots", "skip the SVG plots");
  add_certify_options(opts);  // every point proves upper bounds too, as analyze does
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("sweep", "SPEC [--tbeta 5ms:100ms:5ms] [--payload 0,0.3,0.5] [--jobs N] [--out DIR] "
                     "[--resume] [--force] [--shard K/N]", opts, args, vm, &spec_path))
    return 0;
  const Spec spec = load_spec(spec_path);
  SweepOptions o;
  o.tbeta = parse_tbeta_range("--tbeta", vm["tbeta"].as<std::string>());
  o.payloads = vm.count("payload") ? list_option("--payload", vm["payload"].as<std::string>()) : spec.payloads;
  for (double m : o.payloads)
    if (!(m >= 0)) throw InputError("--payload", "payloads must be >= 0 kg");
  o.controllers.clear();
  for (const std::string& c : vm.count("controller") ? names(vm["controller"].as<std::string>()) : spec.controllers)
    if (proposed(c) || vm.count("controller")) o.controllers.push_back(c);
  if (o.controllers.empty()) o.controllers = default_controllers(true);
  for (const std::string& c : o.controllers)
    if (!proposed(c))
      throw InputError("--controller", "'" + c + "' is not a proposed controller (" + controller_name_list(true) +
                                       "); CTM does not depend on T_beta");
  o.budget = vm.count("budget") ? ranged_option(vm, "budget", 100, limits::kMaxBudget) : spec.analysis.budget;
  o.seed = vm.count("seed") ? seed_option(vm) : spec.analysis.seed;
  o.certify = apply_certify_options(vm, o.certify_options);
  if (vm.count("shard")) std::tie(o.shard_index, o.shard_count) = parse_shard(vm["shard"].as<std::string>());
  SweepRun run;
  run.jobs = static_cast<int>(ranged_option(vm, "jobs", 1, limits::kMaxThreads));
  run.resume = vm.count("resume") > 0;
  run.force = vm.count("force") > 0;
  run.table = &sweep_csv_table();
  const bool plots = !vm.count("no-plots");
  run.progress = &std::cerr;
  run.progress_tty = ::isatty(2);
  const std::string dir = vm.count("out") ? vm["out"].as<std::string>() : "sweep-" + spec.name;
  check_output_folder("--out", dir);
  check_sweep_options(spec, o);

  std::cerr << "sweep " << spec_path << ": " << shard_points(o).size() << " of " << o.tbeta.size() << " points"
            << (o.shard_count > 1 ? " (shard " + vm["shard"].as<std::string>() + ")" : "") << ", budget " << o.budget
            << " evaluations per bound, seed " << o.seed << ", "
            << (o.certify ? "certified upper bounds (tol " + format_number(100 * o.certify_options.tol) + " %, " +
                                std::to_string(o.certify_options.max_boxes) + " boxes per bound)"
                          : std::string("sampled lower bounds only (--no-certify)"))
            << ", " << run.jobs << " worker(s), into " << dir << "\n";
  const SweepOutcome out = run_sweep(spec, sha256_file(spec_path), o, dir, run);
  const SweepTables tables = write_sweep_tables(dir, out, plots);
  std::cout << tables.summary;
  std::cerr << "sweep: " << out.computed << " points computed, " << out.resumed << " resumed, in " << out.seconds
            << " s; wrote " << dir << "/sweep.csv, sweep.json" << (tables.plotted ? ", sweep_*.svg" : "")
            << (plots && !tables.plotted ? " (no plots: this shard has no point)" : "") << "\n";
  return 0;
}

const Registration reg({"sweep", "bounds, k_o intervals and simulated error against T_beta (resumable, shardable)",
                        &run, 60});

}  // namespace
}  // namespace cdcsynth::cli
