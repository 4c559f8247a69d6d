// cdcsynth merge: the shards of one sweep (cdcsynth sweep --shard K/N) into the files an
// unsharded sweep writes.
#include <iostream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "command.hpp"

namespace cdcsynth::cli {
namespace {

int run(const std::vector<std::string>& args) {
  po::options_description opts("Options");
  opts.add_options()("out,o", po::value<std::string>(), "folder for the merged sweep (required)")
                    ("no-plots", "skip the SVG plots")
                    ("help,h", "show this help");
  po::options_description all;
  all.add(opts);
  all.add_options()("dirs", po::value<std::vector<std::string>>(), "shard folders");
  po::positional_options_description pos;
  pos.add("dirs", -1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw InputError("cdcsynth merge", std::string(e.what()) + " (see cdcsynth merge --help)");
  }
  if (vm.count("help")) {
    std::cout << "Usage: cdcsynth merge DIR... --out DIR\n\nMerges the shard folders of one sweep.\n\n" << opts << "\n";
    return 0;
  }
  if (!vm.count("out")) throw InputError("--out", "give the folder for the merged sweep");
  if (!vm.count("dirs")) throw InputError("cdcsynth merge", "give the shard folders to merge");
  check_output_folder("--out", vm["out"].as<std::string>());
  const std::string dir = vm["out"].as<std::string>();
  const SweepOutcome out = merge_sweeps(vm["dirs"].as<std::vector<std::string>>(), dir, &std::cerr);
  std::cout << write_sweep_tables(dir, out, !vm.count("no-plots")).summary;
  return 0;
}

const Registration reg({"merge", "merge the shards of a sweep (--shard K/N) into one sweep folder", &run, 70});

}  // namespace
}  // namespace cdcsynth::cli
