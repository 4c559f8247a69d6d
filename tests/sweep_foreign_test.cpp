// No foreign data in a sweep (issue 13): --resume and merge keep only records of this sweep
// (its sweep_id, an index inside it, each point once), a garbage line costs only itself,
// and JSON on disk that lacks keys is refused naming the file and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "sweep_util.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::read;

struct ForeignSweep : test::SweepSpec {
  ForeignSweep() : SweepSpec("planar2") {}
  SweepOptions options(long budget = 100) const {
    SweepOptions o;
    o.tbeta = {0.01, 0.05};
    o.payloads = {0.0};
    o.budget = budget;
    o.certify_options.max_boxes = 100;
    return o;
  }
  SweepRun quiet(bool resume = false, std::ostream* log = nullptr) const {
    SweepRun r;
    r.table = &sweep_csv_table();  // sweep.csv kept while points finish, as the CLI does
    r.resume = resume;
    r.progress = log;
    return r;
  }
};

// Two finished sweeps that differ only in their budget, shared by the tests below.
const std::string& sweep_dir(long budget) {
  static std::map<long, std::string> dirs;
  if (!dirs.count(budget)) {
    ForeignSweep f;
    dirs[budget] = test::temp_dir("foreign_ref_" + std::to_string(budget));
    f.sweep(f.options(budget), dirs[budget], f.quiet());
  }
  return dirs[budget];
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(SweepForeign, ResumeKeepsOnlyThisSweepsRecordsOncePerPoint) {
  ForeignSweep f;
  const std::string dir = test::temp_dir("foreign_resume");
  fs::copy(sweep_dir(100), dir, fs::copy_options::recursive);
  const std::vector<std::string> mine = lines_of(read(fs::path(dir) / "points.jsonl"));
  const std::vector<std::string> theirs = lines_of(read(fs::path(sweep_dir(200)) / "points.jsonl"));
  ASSERT_EQ(mine.size(), 2u);
  json outside = json::parse(mine[1]);
  outside["index"] = 42;  // in a 2-point sweep
  // Point 1 is lost; in its place: another sweep's record of point 1, a record with index
  // 42, a garbage line, and point 0 twice.
  std::ofstream(fs::path(dir) / "points.jsonl")
      << mine[0] << "\n" << theirs[1] << "\n" << outside.dump() << "\n{not json\n" << mine[0] << "\n";
  fs::remove(fs::path(dir) / "sweep.json");
  std::ostringstream log;
  const SweepOutcome out = f.sweep(f.options(), dir, f.quiet(true, &log));
  EXPECT_EQ(out.resumed, 1u);
  EXPECT_EQ(out.computed, 1u);  // point 1 again, not taken from the other sweep
  EXPECT_NE(log.str().find("belongs to another sweep"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("index: 42 is outside this sweep's 2 points"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("not JSON"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("a second record of the same point"), std::string::npos) << log.str();
  for (const char* file : {"points.jsonl", "sweep.csv", "sweep.json"})
    EXPECT_EQ(read(fs::path(dir) / file), read(fs::path(sweep_dir(100)) / file)) << file;
}

TEST(SweepForeign, AGarbageLineInTheMiddleCostsOnlyItself) {
  ForeignSweep f;
  const std::string dir = test::temp_dir("foreign_garbage");
  fs::copy(sweep_dir(100), dir, fs::copy_options::recursive);
  const std::vector<std::string> mine = lines_of(read(fs::path(dir) / "points.jsonl"));
  std::ofstream(fs::path(dir) / "points.jsonl") << mine[0] << "\n\x01garbage\n" << mine[1] << "\n";
  const SweepOutcome out = f.sweep(f.options(), dir, f.quiet(true));
  EXPECT_EQ(out.resumed, 2u);  // before: every line after the garbage was lost
  EXPECT_EQ(out.computed, 0u);
  EXPECT_EQ(read(fs::path(dir) / "sweep.json"), read(fs::path(sweep_dir(100)) / "sweep.json"));
}

TEST(SweepForeign, MergeTakesOnlyEachShardsOwnPoints) {
  ForeignSweep f;
  std::vector<std::string> shards;
  for (int k = 1; k <= 2; ++k) {
    SweepOptions o = f.options();
    o.shard_index = k, o.shard_count = 2;
    shards.push_back(test::temp_dir("foreign_shard" + std::to_string(k)));
    f.sweep(o, shards.back(), f.quiet());
  }
  // Shard 1 also carries a copy of shard 2's point and a point with index 10.
  const std::string other = read(fs::path(shards[1]) / "points.jsonl");
  json ten = json::parse(lines_of(other)[0]);
  ten["index"] = 10;
  std::ofstream(fs::path(shards[0]) / "points.jsonl", std::ios::app) << other << ten.dump() << "\n";
  std::ostringstream log;
  const std::string merged = test::temp_dir("foreign_merged");
  const SweepOutcome out = ForeignSweep::merge(shards, merged, &log);
  EXPECT_EQ(out.resumed, 2u);
  EXPECT_NE(log.str().find("dropped point 1, which is not one of shard 1/2's"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("index: 10 is outside"), std::string::npos) << log.str();
  EXPECT_EQ(read(fs::path(merged) / "sweep.json"), read(fs::path(sweep_dir(100)) / "sweep.json"));
}

TEST(SweepForeign, ManifestOrSweepJsonWithoutAKeyIsRefusedNamingIt) {
  ForeignSweep f;
  const std::string dir = test::temp_dir("foreign_keys");
  fs::copy(sweep_dir(100), dir, fs::copy_options::recursive);
  json m = json::parse(read(fs::path(dir) / "manifest.json"));
  m["sweep"].erase("tbeta_s");
  std::ofstream(fs::path(dir) / "manifest.json") << m.dump();
  try {
    f.sweep(f.options(), dir, f.quiet(true));
    ADD_FAILURE() << "accepted a manifest without sweep.tbeta_s";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json: sweep.tbeta_s: missing"), std::string::npos) << e.what();
  }
  // report --sweep reads sweep.json: every key it uses is checked first.
  const std::string done = test::temp_dir("foreign_keys_json");
  fs::copy(sweep_dir(100), done, fs::copy_options::recursive);
  EXPECT_NO_THROW(check_sweep_for_report(done, f.sha));
  json s = json::parse(read(fs::path(done) / "sweep.json"));
  s["largest_certified"]["split"].erase("theorem2");
  std::ofstream(fs::path(done) / "sweep.json") << s.dump();
  try {
    check_sweep_for_report(done, f.sha);
    ADD_FAILURE() << "accepted a sweep.json without largest_certified.split.theorem2";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.json: largest_certified.split.theorem2: missing"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(check_sweep_for_report(sweep_dir(100), "another spec's sha"), InputError);
}

}  // namespace
}  // namespace cdcsynth
