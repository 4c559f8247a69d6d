#pragma once
// Subcommands register themselves (one file each: cmd_<name>.cpp), so adding a command
// touches no other file. main() dispatches and maps exceptions to exit codes:
// InputError and usage errors -> 2, NumericalError -> 3.
#include <boost/program_options.hpp>
#include <string>
#include <vector>

#include "cdcsynth/analysis/certify.hpp"
#include "cdcsynth/model/spec.hpp"

namespace cdcsynth::cli {

struct Command {
  std::string name;
  std::string summary;  // one line for `cdcsynth --help`
  int (*run)(const std::vector<std::string>& args);  // args after the command name
  int order;  // position in --help
};

std::vector<Command>& registry();

struct Registration {
  explicit Registration(Command c) { registry().push_back(std::move(c)); }
};

namespace po = boost::program_options;

/// Parses `args` with `options` and one positional SPEC (when `spec` is non-null).
/// Prints help and returns false when --help was given. Throws InputError on bad usage.
bool parse_options(const std::string& command, const std::string& usage,
                   po::options_description& options, const std::vector<std::string>& args,
                   po::variables_map& vm, std::string* spec);

/// vm[name] (declared as po::value<long>) when it lies in lo..hi; otherwise InputError
/// naming --name and the range (limits: cdcsynth/model/limits.hpp).
long ranged_option(const po::variables_map& vm, const std::string& name, long lo, long hi);
/// --seed: 0..4294967295 (a negative seed is refused, not wrapped).
unsigned seed_option(const po::variables_map& vm);

/// Parses a duration option ("10ms", "0.01s", "0.01"); throws InputError naming the option.
double duration_option(const std::string& option, const std::string& text);
/// Parses a comma-separated list of reals of length n (n = 0: any length).
std::vector<double> list_option(const std::string& option, const std::string& text, size_t n = 0);

/// The proposed controllers' gain overrides, the same for every command that takes them
/// (analyze, check, simulate): --ko --ks --gamma --delta --kv --kp.
void add_gain_options(po::options_description& options);
/// Applies the overrides given to `gains` (a robot of n joints); each is checked as the
/// spec's own gains are (InputError naming the option and what is allowed).
void apply_gain_options(const po::variables_map& vm, int n, ProposedGains& gains);

/// The certification options, the same for analyze, check, sweep and report: --tol,
/// --certify-budget, --certify-seconds, --no-certify (defaults: certify.hpp's).
void add_certify_options(po::options_description& options);
/// Reads them into `out`; returns false for --no-certify. InputError naming the option for a
/// value out of range.
bool apply_certify_options(const po::variables_map& vm, CertifyOptions& out);

}  // namespace cdcsynth::cli

namespace cdcsynth {
struct Spec;
namespace cli {
/// `simulate --controller exported:DIR` (cmd_export.cpp): the exported C code in the loop,
/// beside the built-in controller it was exported from, at each payload (empty: the spec's).
int simulate_exported(const Spec& spec, const std::string& dir, const std::vector<double>& payloads,
                      bool saturate, int jobs);
}  // namespace cli
}  // namespace cdcsynth
