// Sweeps: the T_beta grid, resume after a crash mid-write, shards merged = unsharded, and
// the mixes that are refused (exit 2). Small budgets and three points keep it fast.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "sweep_util.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

namespace fs = std::filesystem;

using test::read;

struct SweepFixture : test::SweepSpec {
  SweepFixture() : SweepSpec("paper3dof") {}
  SweepOptions options() const {
    SweepOptions o;
    o.tbeta = {0.01, 0.03, 0.05};
    o.payloads = {0.0};
    o.budget = 200;
    o.seed = 1;
    o.certify_options.max_boxes = 100;  // certified as the CLI does, on a small budget
    return o;
  }
  SweepRun quiet(int jobs = 1) const {
    SweepRun r;
    r.jobs = jobs;
    r.table = &sweep_csv_table();  // sweep.csv kept while points finish, as the CLI does
    return r;
  }
};

// One uninterrupted reference sweep, shared by the tests below.
const std::string& reference_dir() {
  static const std::string dir = [] {
    SweepFixture f;
    const std::string d = test::temp_dir("sweep_reference");
    f.sweep(f.options(), d, f.quiet());
    return d;
  }();
  return dir;
}

TEST(Sweep, TbetaRangeIncludesItsEndAndShardsInterleave) {
  const std::vector<double> t = parse_tbeta_range("--tbeta", "5ms:100ms:5ms");
  ASSERT_EQ(t.size(), 20u);
  EXPECT_DOUBLE_EQ(t.front(), 0.005);
  EXPECT_DOUBLE_EQ(t.back(), 0.1);
  EXPECT_EQ(parse_tbeta_range("--tbeta", "10ms,50ms").size(), 2u);
  EXPECT_THROW(parse_tbeta_range("--tbeta", "5ms:1ms:1ms"), InputError);
  EXPECT_THROW(parse_shard("3/2"), InputError);
  EXPECT_THROW(parse_shard("1-2"), InputError);
  SweepOptions o;
  o.tbeta = t;
  std::tie(o.shard_index, o.shard_count) = parse_shard("2/3");
  const std::vector<size_t> mine = shard_points(o);
  ASSERT_EQ(mine.size(), 7u);
  EXPECT_EQ(mine[0], 1u);
  EXPECT_EQ(mine[1], 4u);
}

TEST(Sweep, CsvHasOneRowPerPointInOrder) {
  const std::string csv = read(fs::path(reference_dir()) / "sweep.csv");
  std::istringstream in(csv);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].rfind("index,tbeta_s,paper_N", 0), 0u);
  EXPECT_EQ(lines[1].rfind("0,0.01,", 0), 0u);
  EXPECT_EQ(lines[3].rfind("2,0.05,", 0), 0u);
  EXPECT_NE(lines[0].find("theorem2_p0kg_s_max_inf"), std::string::npos);
}

TEST(Sweep, ResumeAfterACrashMidWriteGivesTheSameFiles) {
  SweepFixture f;
  const std::string dir = test::temp_dir("sweep_crash");
  fs::copy(reference_dir(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  // A crash while the last record was being written: half of its line is on disk, and the
  // CSV row too; sweep.json of the finished run is gone.
  const fs::path jsonl = fs::path(dir) / "points.jsonl";
  std::string text = read(jsonl);
  const size_t last = text.rfind('\n', text.size() - 2) + 1;
  fs::resize_file(jsonl, last + (text.size() - last) / 2);
  const fs::path csv = fs::path(dir) / "sweep.csv";
  fs::resize_file(csv, fs::file_size(csv) - 7);
  fs::remove(fs::path(dir) / "sweep.json");
  std::ostringstream log;
  SweepRun run = f.quiet();
  run.resume = true;
  run.progress = &log;
  const SweepOutcome out = f.sweep(f.options(), dir, run);
  EXPECT_EQ(out.computed, 1u);
  EXPECT_EQ(out.resumed, 2u);
  EXPECT_NE(log.str().find("dropped an incomplete record"), std::string::npos) << log.str();
  EXPECT_EQ(read(csv), read(fs::path(reference_dir()) / "sweep.csv"));
  EXPECT_EQ(read(fs::path(dir) / "sweep.json"), read(fs::path(reference_dir()) / "sweep.json"));
}

TEST(Sweep, ShardsInWorkerProcessesMergeIntoTheUnshardedSweep) {
  SweepFixture f;
  std::vector<std::string> shards;
  for (int k = 1; k <= 2; ++k) {
    SweepOptions o = f.options();
    o.shard_index = k, o.shard_count = 2;
    shards.push_back(test::temp_dir("sweep_shard" + std::to_string(k)));
    f.sweep(o, shards.back(), f.quiet(2));  // forked workers
  }
  const std::string merged = test::temp_dir("sweep_merged");
  const SweepOutcome out = SweepFixture::merge(shards, merged, nullptr);
  EXPECT_TRUE(out.complete);
  EXPECT_EQ(read(fs::path(merged) / "sweep.csv"), read(fs::path(reference_dir()) / "sweep.csv"));
  EXPECT_EQ(read(fs::path(merged) / "sweep.json"), read(fs::path(reference_dir()) / "sweep.json"));
  // A missing shard, or a shard given twice, is refused.
  EXPECT_THROW(SweepFixture::merge({shards[0]}, test::temp_dir("sweep_merged_partial"), nullptr), InputError);
  EXPECT_THROW(SweepFixture::merge({shards[0], shards[0]}, test::temp_dir("sweep_merged_twice"), nullptr), InputError);
}

TEST(Sweep, RefusesToMixSweeps) {
  SweepFixture f;
  const std::string dir = test::temp_dir("sweep_mix");
  fs::copy(reference_dir(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  SweepOptions other = f.options();
  other.budget = 300;
  SweepRun resume = f.quiet();
  resume.resume = true;
  EXPECT_THROW(f.sweep(other, dir, resume), InputError);  // other options
  SweepOptions all = f.options();
  all.certify_options.decided_fraction = 1.0;  // --certify-all: decided bounds' budget differs
  EXPECT_THROW(f.sweep(all, dir, resume), InputError);
  SweepOptions so = f.options();
  so.certify_options.decided_second_order = true;  // decided bounds' forms differ
  EXPECT_THROW(f.sweep(so, dir, resume), InputError);
  SweepOptions span = f.options();
  span.certify_options.root_span = 0;  // one cell per root box
  EXPECT_THROW(f.sweep(span, dir, resume), InputError);
  SweepOptions matrix = f.options();
  matrix.certify_options.second_order_matrix = false;  // M, M_inf first-order only
  EXPECT_THROW(f.sweep(matrix, dir, resume), InputError);
  EXPECT_THROW(run_sweep(f.spec, "0000", f.options(), dir, resume), InputError);  // other spec
  EXPECT_THROW(f.sweep(f.options(), dir, f.quiet()), InputError);  // same, no --resume
  // Shards of two different sweeps do not merge.
  SweepOptions a = f.options(), b = other;
  a.tbeta = b.tbeta = {0.01, 0.02};
  a.shard_index = 1, b.shard_index = 2;
  a.shard_count = b.shard_count = 2;
  const std::string da = test::temp_dir("sweep_mix_a"), db = test::temp_dir("sweep_mix_b");
  f.sweep(a, da, f.quiet());
  f.sweep(b, db, f.quiet());
  EXPECT_THROW(SweepFixture::merge({da, db}, test::temp_dir("sweep_mix_merged"), nullptr), InputError);
}

TEST(Sweep, CliExitsWith2OnAnotherSweepAndResumesWithForce) {
  const std::string dir = test::temp_dir("sweep_cli");
  const std::string base = "sweep " + test::source_path("specs/paper3dof.yaml") +
                           " --tbeta 10ms --payload 0 --no-plots --jobs 1 --certify-budget 100 --out " + dir;
  ASSERT_EQ(test::run_cli(base + " --budget 200").exit_code, 0);
  const test::RunResult mixed = test::run_cli(base + " --budget 300 --resume");
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_NE(mixed.out.find("holds another sweep (differs in: budget)"), std::string::npos) << mixed.out;
  EXPECT_EQ(test::run_cli(base + " --budget 300 --force").exit_code, 0);
  EXPECT_EQ(test::run_cli("merge --out " + dir + "_m " + dir + "_none").exit_code, 2);
}

}  // namespace
}  // namespace cdcsynth
