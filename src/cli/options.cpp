// Argument handling shared by every command: the registry, parsing with one positional
// SPEC, and checked numeric options (ranges from cdcsynth/model/limits.hpp). Kept apart
// from main() so that tests/fuzz/fuzz_cli_args.cpp can drive it.
#include <cmath>
#include <iostream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"
#include "command.hpp"

namespace cdcsynth::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

bool parse_options(const std::string& command, const std::string& usage,
                   po::options_description& options, const std::vector<std::string>& args,
                   po::variables_map& vm, std::string* spec) {
  options.add_options()("help,h", "show this help");
  po::options_description all;
  all.add(options);
  po::positional_options_description pos;
  if (spec) {
    all.add_options()("spec", po::value<std::string>(), "spec file");
    pos.add("spec", 1);
  }
  try {
    po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    // Boost 1.74 formats its message by replacing %original_token% (and the like) with the
    // argument; an argument that itself holds such a token makes what() loop forever
    // (found by tests/fuzz/fuzz_cli_args). Such an argument is named without boost's text.
    for (const std::string& a : args)
      if (a.find('%') != std::string::npos)
        throw InputError("cdcsynth " + command, "cannot parse the argument '" + a +
                                                    "' (see cdcsynth " + command + " --help)");
    throw InputError("cdcsynth " + command, std::string(e.what()) +
                                                " (see cdcsynth " + command + " --help)");
  }
  // boost reads "nan" and "inf" as doubles; no option of ours means them.
  for (const auto& [name, value] : vm)
    if (const double* d = boost::any_cast<double>(&value.value()); d && !std::isfinite(*d))
      throw InputError("--" + name, "must be a finite number");
  if (vm.count("help")) {
    std::cout << "Usage: cdcsynth " << command << " " << usage << "\n\n" << options << "\n";
    return false;
  }
  if (spec) {
    if (!vm.count("spec"))
      throw InputError("cdcsynth " + command, "missing SPEC (a robot spec file, e.g. "
                                              "specs/paper3dof.yaml); see cdcsynth " +
                                                  command + " --help");
    *spec = vm["spec"].as<std::string>();
  }
  return true;
}

long ranged_option(const po::variables_map& vm, const std::string& name, long lo, long hi) {
  const long v = vm[name].as<long>();
  check_range(v, lo, hi, "--" + name);
  return v;
}

unsigned seed_option(const po::variables_map& vm) {
  return static_cast<unsigned>(ranged_option(vm, "seed", 0, 4294967295L));
}

double duration_option(const std::string& option, const std::string& text) {
  auto v = parse_duration(text);
  if (!v || !(*v > 0))
    throw InputError(option, "'" + text + "' is not a positive duration; write e.g. 10ms, 0.05s");
  return *v;
}

std::vector<double> list_option(const std::string& option, const std::string& text, size_t n) {
  auto v = parse_real_list(text);
  if (!v) throw InputError(option, "'" + text + "' is not a comma-separated list of numbers");
  if (n && v->size() != n)
    throw InputError(option, "expected " + std::to_string(n) + " comma-separated numbers, got " +
                                 std::to_string(v->size()));
  return *v;
}

void add_gain_options(po::options_description& opts) {
  opts.add_options()
    ("ko", po::value<double>(), "override k_o, rad/s^2 (>= 0)")
    ("ks", po::value<double>(), "override k_s, 1/s (> 0)")
    ("gamma", po::value<double>(), "override gamma, rad/s (> 0)")
    ("delta", po::value<double>(), "override Delta, rad/s (>= 0)")
    ("kv", po::value<std::string>(), "override K_v, 1/s (> 0): one value or one per joint")
    ("kp", po::value<std::string>(), "override K_p, 1/s^2 (> 0): one value or one per joint");
}

namespace {

double gain(const po::variables_map& vm, const char* name, bool zero_allowed, const char* unit) {
  const double v = vm[name].as<double>();
  if (!std::isfinite(v) || v < 0 || (!zero_allowed && v == 0))
    throw InputError(std::string("--") + name, std::string("must be ") + (zero_allowed ? ">= 0 " : "> 0 ") + unit);
  return v;
}

VecN gain_vector(const po::variables_map& vm, const char* name, int n, const char* unit) {
  const std::string option = std::string("--") + name;
  const std::vector<double> v = list_option(option, vm[name].as<std::string>());
  if (v.size() != 1 && static_cast<int>(v.size()) != n)
    throw InputError(option, "give one value or " + std::to_string(n) + " (one per joint)");
  VecN out(n);
  for (int i = 0; i < n; ++i) {
    out[i] = v.size() == 1 ? v[0] : v[i];
    if (!std::isfinite(out[i]) || !(out[i] > 0))
      throw InputError(option, std::string("every entry must be > 0 ") + unit + " (otherwise A of (7) is not Hurwitz)");
  }
  return out;
}

}  // namespace

void apply_gain_options(const po::variables_map& vm, int n, ProposedGains& g) {
  if (vm.count("ko")) g.ko = gain(vm, "ko", true, "rad/s^2");
  if (vm.count("ks")) g.ks = gain(vm, "ks", false, "1/s");
  if (vm.count("gamma")) g.gamma = gain(vm, "gamma", false, "rad/s (the bound on ||s|| to certify)");
  if (vm.count("delta")) g.delta = gain(vm, "delta", true, "rad/s (the boundary-layer width)");
  if (vm.count("kv")) g.kv = gain_vector(vm, "kv", n, "1/s");
  if (vm.count("kp")) g.kp = gain_vector(vm, "kp", n, "1/s^2");
}

void add_certify_options(po::options_description& opts) {
  opts.add_options()
    ("tol", po::value<double>()->default_value(CertifyOptions{}.tol), "certified bounds: stop when upper <= (1 + tol) lower, and for M, M_inf below 1 when 1 - upper >= (1 - lower)/(1 + tol) (default 1 %)")
    ("certify-budget", po::value<long>(), "certified bounds: boxes per bound at most (default 40000)")
    ("certify-seconds", po::value<double>(), "certified bounds: wall seconds per bound at most (default: no limit, so results do not depend on the load)")
    ("certify-all", "certified bounds: the full budget for every bound, also for those whose results already fail with the sampled lower bounds (by default these get a tenth, with first-order forms only: no upper bound could change their verdict)")
    ("no-certify", "sampled lower bounds only (faster); then nothing is called certified");
}

bool apply_certify_options(const po::variables_map& vm, CertifyOptions& out) {
  const double tol = vm["tol"].as<double>();
  if (!(tol > 0 && tol < 1)) throw InputError("--tol", "must be in (0, 1), e.g. 0.01 for 1 %");
  out.tol = tol;
  if (vm.count("certify-budget")) {
    const long boxes = vm["certify-budget"].as<long>();
    if (boxes < 1) throw InputError("--certify-budget", "must be at least 1 box");
    out.max_boxes = boxes;
  }
  if (vm.count("certify-seconds")) {
    const double s = vm["certify-seconds"].as<double>();
    if (!(s > 0)) throw InputError("--certify-seconds", "must be > 0 s");
    out.max_seconds = s;
  }
  if (vm.count("certify-all")) out.decided_fraction = 1.0;
  return !vm.count("no-certify");
}

}  // namespace cdcsynth::cli
