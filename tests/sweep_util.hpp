#pragma once
// The sweep tests' spec and what `cdcsynth sweep` and `cdcsynth merge` do with it: run (or
// merge) in studies/, then draw the tables of report/sweep.hpp (no plots).
#include <ostream>
#include <string>
#include <vector>

#include "cdcsynth/io/sha256.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "test_util.hpp"

namespace cdcsynth::test {

struct SweepSpec {
  Spec spec;
  std::string sha;
  explicit SweepSpec(const std::string& name)
      : spec(load_spec(source_path("specs/" + name + ".yaml"))), sha(sha256_file(source_path("specs/" + name + ".yaml"))) {}

  SweepOutcome sweep(const SweepOptions& o, const std::string& dir, const SweepRun& run) const {
    SweepOutcome out = run_sweep(spec, sha, o, dir, run);
    write_sweep_tables(dir, out, false);
    return out;
  }
  static SweepOutcome merge(const std::vector<std::string>& dirs, const std::string& out, std::ostream* log) {
    SweepOutcome o = merge_sweeps(dirs, out, log);
    write_sweep_tables(out, o, false);
    return o;
  }
};

}  // namespace cdcsynth::test
