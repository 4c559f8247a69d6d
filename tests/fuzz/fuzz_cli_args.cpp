// Fuzzes the command-line layer: the input, split at newlines, is an argument list parsed
// with the options the commands declare (src/cli/options.cpp: parse_options, the checked
// integer options, durations, lists, --tbeta ranges, --shard). Any input must be accepted
// or refused with an InputError. Seeds: tests/fuzz/corpus/cli.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "command.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cdcsynth;
  using namespace cdcsynth::cli;
  std::vector<std::string> args;
  std::stringstream in(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string a; std::getline(in, a);) args.push_back(a);
  po::options_description opts("Options");
  opts.add_options()
    ("tbeta", po::value<std::string>(), "")("payload", po::value<std::string>(), "")
    ("seed", po::value<long>(), "")("budget", po::value<long>(), "")("threads", po::value<long>()->default_value(2), "")
    ("jobs,j", po::value<long>()->default_value(2), "")("samples", po::value<long>()->default_value(200), "")
    ("ko", po::value<double>(), "")("gamma", po::value<double>(), "")("kv", po::value<std::string>(), "")
    ("shard", po::value<std::string>(), "")("out,o", po::value<std::string>(), "")
    ("range", po::value<std::vector<std::string>>()->composing(), "")("resume", "")("no-plots", "");
  po::variables_map vm;
  std::string spec;
  try {
    if (!parse_options("fuzz", "SPEC", opts, args, vm, &spec)) return 0;
    if (vm.count("seed")) (void)seed_option(vm);
    if (vm.count("budget")) (void)ranged_option(vm, "budget", 100, limits::kMaxBudget);
    (void)ranged_option(vm, "threads", 1, limits::kMaxThreads);
    (void)ranged_option(vm, "jobs", 1, limits::kMaxThreads);
    (void)ranged_option(vm, "samples", 0, limits::kMaxSamples);
    if (vm.count("tbeta")) (void)parse_tbeta_range("--tbeta", vm["tbeta"].as<std::string>());
    if (vm.count("payload")) (void)list_option("--payload", vm["payload"].as<std::string>());
    if (vm.count("kv")) (void)list_option("--kv", vm["kv"].as<std::string>(), 3);
    if (vm.count("shard")) (void)parse_shard(vm["shard"].as<std::string>());
    if (vm.count("tbeta")) (void)duration_option("--tbeta", vm["tbeta"].as<std::string>());
  } catch (const InputError&) {
  }
  return 0;
}
