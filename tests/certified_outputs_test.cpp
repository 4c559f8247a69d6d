// Issue 11 §4, §5, §7 in the sweep and the report: a sweep's `certified` comes from the proven
// upper bounds and `largest_certified` from those verdicts, the sampled ones are reported
// apart (`sampled_pass`, `largest_sampled_optimistic`); --no-certify calls nothing certified;
// report.json carries the per-cell bounds and the report draws them. One T_beta of a small
// arm (planar2 with 1 % mass and inertia errors, no payload, k_o = 2000 rad/s^2, which the split
// variant's corollaries certify) keeps it fast.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/io/sha256.hpp"
#include "cdcsynth/report/report.hpp"
#include "cdcsynth/report/sweep.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// planar2 with small errors, no payload and a large k_o: its split corollaries pass with the
// sampled bounds, and with 1000 boxes per bound with the proven ones too.
std::string certified_outputs_spec(double ko = 2000) {
  static std::map<double, std::string> paths;
  if (paths.count(ko)) return paths[ko];
  const std::string path = [ko] {
    // temp_dir clears its folder: one folder per spec.
    const std::string dir = test::temp_dir("certified_outputs_spec" + std::to_string(paths.size()));
    std::string text = test::read(test::source_path("specs/planar2.yaml"));
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"payload: [0, 0.5]", "payload: [0, 0]"},
                                   {"mass: 0.05", "mass: 0.01"}, {"inertia: 0.05", "inertia: 0.01"}})
      text.replace(text.find(from), from.size(), to);
    std::ostringstream ko_text;
    ko_text.precision(17);
    ko_text << ko;
    const std::string p = dir + "/planar2_ko" + ko_text.str() + ".yaml";
    std::ofstream(p) << text << "gains: {kv: 20, kp: 100, ks: 100, ko: " << ko_text.str() << ", gamma: 0.1, delta: 0.01}\n";
    return p;
  }();
  return paths[ko] = path;
}

// One point at 50 ms, sampled budget 400, with `boxes` per certified bound; returns sweep.json.
json certified_outputs_sweep(const std::string& name, long boxes, double ko = 2000) {
  const std::string path = certified_outputs_spec(ko);
  const Spec spec = load_spec(path);
  SweepOptions o;
  o.tbeta = {0.05};
  o.payloads = {0.0};
  o.budget = 400;
  o.certify_options.max_boxes = boxes;
  const std::string dir = test::temp_dir(name);
  SweepRun run;
  write_sweep_tables(dir, run_sweep(spec, sha256_file(path), o, dir, run), false);
  return test::read_json(dir + "/sweep.json");
}

// For every variant and result: largest_certified follows the records' `certified`,
// largest_sampled_optimistic their `sampled_pass`. Returns how many (variant, result) pairs
// have the two verdicts differ.
int check_summaries_follow_verdicts(const json& s) {
  int differ = 0;
  const json& record = s.at("points").at(0);
  for (const char* v : {"paper", "tight", "split"})
    for (const char* c : {"theorem1", "corollary1", "theorem2", "corollary2"}) {
      const json& cond = record.at("variants").at(v).at("conditions").at(c);
      const bool certified = cond.at("certified"), sampled = cond.at("sampled_pass");
      EXPECT_EQ(cond.at("from"), "upper bounds") << v << " " << c;
      EXPECT_EQ(s.at("largest_certified").at(v).at(c).at("largest_tbeta_s").is_number(), certified) << v << " " << c;
      EXPECT_EQ(s.at("largest_sampled_optimistic").at(v).at(c).at("largest_tbeta_s").is_number(), sampled) << v << " " << c;
      // The sampled verdict is the one of the sampled intervals.
      EXPECT_EQ(record.at("variants").at(v).at("conditions_sampled").at(c).at("sampled_pass"), sampled);
      EXPECT_FALSE(record.at("variants").at(v).at("conditions_sampled").at(c).at("certified").get<bool>());
      differ += certified != sampled;
    }
  return differ;
}

TEST(CertifiedOutputs, SweepCertifiesFromUpperBoundsAndReportsTheSampledApart) {
  // One box per bound (each cell's root box) with k_o just above the sampled threshold of
  // Corollary 1 (split): the proven upper bounds lie above the sampled ones, so that condition
  // passes with the sampled bounds and is not certified. (N, M do not depend on k_o, so the
  // threshold is the one of the k_o = 2000 sweep.)
  const json first = certified_outputs_sweep("certified_outputs_threshold", 1);
  const double threshold =
      first.at("points").at(0).at("variants").at("split").at("conditions_sampled").at("corollary1").at("lower");
  const json loose = certified_outputs_sweep("certified_outputs_loose", 1, threshold * (1 + 1e-6));
  EXPECT_EQ(loose.at("sweep").at("certify").at("boxes_per_bound"), 1);
  const json& n = loose.at("points").at(0).at("variants").at("split").at("bounds").at("N");
  EXPECT_EQ(n.at("status"), "budget");
  EXPECT_TRUE(n.at("upper").is_null() || n.at("upper").get<double>() > n.at("value").get<double>()) << n.dump();
  EXPECT_FALSE(n.contains("cells")) << "a sweep record keeps no per-cell columns";
  EXPECT_GT(check_summaries_follow_verdicts(loose), 0) << "no verdict differs: the test proves nothing";
  EXPECT_TRUE(loose.at("largest_sampled_optimistic").at("split").at("corollary1").at("largest_tbeta_s").is_number());
  EXPECT_TRUE(loose.at("largest_certified").at("split").at("corollary1").at("largest_tbeta_s").is_null());
  // Enough boxes: Corollary 1 (split) is certified at 50 ms.
  const json tight = certified_outputs_sweep("certified_outputs_tight", 1000);
  check_summaries_follow_verdicts(tight);
  EXPECT_EQ(tight.at("largest_certified").at("split").at("corollary1").at("largest_tbeta_s"), 0.05);
  const json& m = tight.at("points").at(0).at("variants").at("split").at("bounds").at("M");
  ASSERT_TRUE(m.at("worst_cell").is_object()) << "a record keeps the worst cell";
  EXPECT_LE(m.at("worst_cell").at("upper").get<double>(), m.at("upper").get<double>());
  EXPECT_TRUE(m.at("certify_seconds").is_null()) << "a record holds no clock";
}

// A bound whose every result already has an empty k_o interval with the sampled lower bounds
// is "decided": no upper bound can change a verdict or an interval, so it gets a tenth of the
// budget (paper3dof at 50 ms with its payload range: the paper variant's N is vacuous, the
// tight variant's M is above 1 and its Theorem 1's sides are far apart; the split variant's
// Corollary 1 has an interval). With the full budget (--certify-all) every verdict and every
// certified interval's emptiness is the same.
TEST(CertifiedOutputs, BoundsWhoseResultsAlreadyFailWithTheSampledBoundsGetATenthOfTheBudget) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  AnalysisOptions o;
  o.tbeta = {0.05};
  o.variants = {LemmaVariant::Paper, LemmaVariant::Tight, LemmaVariant::Split};
  o.budget = 1000;
  o.certify = true;
  o.certify_options.max_boxes = 1500;
  const AnalysisResult cut = run_analysis(run_inputs(spec), o);
  o.certify_options.decided_fraction = 1.0;
  const AnalysisResult full = run_analysis(run_inputs(spec), o);
  const BoundKind kinds[4] = {BoundKind::N, BoundKind::M, BoundKind::N_inf, BoundKind::M_inf};
  int decided = 0, refined = 0;
  for (size_t v = 0; v < 3; ++v) {
    const VariantAnalysis& a = cut.runs[0].variants[v];
    const VariantAnalysis& b = full.runs[0].variants[v];
    for (BoundKind k : kinds) {
      bool all_empty = true;  // every result on this bound, with the sampled bounds
      for (int i = 0; i < 4; ++i)
        if (result_info(i).n_bound == k || result_info(i).m_bound == k) all_empty = all_empty && !a.conditions[i].feasible;
      const BoundResult& x = a.bound(k);
      const std::string what = std::string(to_string(a.variant)) + " " + to_string(k);
      if (all_empty && b.bound(k).certify_status == "budget") {
        ++decided;
        EXPECT_EQ(x.certify_status, "decided") << what;
        EXPECT_LE(x.boxes, 151) << what;  // a budget stop counts the box it stops at
        EXPECT_GE(b.bound(k).boxes, 1500) << what;
        EXPECT_NE(x.certify_note.find("no upper bound can change a verdict"), std::string::npos) << x.certify_note;
        EXPECT_NE(x.certify_note.find("first-order forms only"), std::string::npos) << x.certify_note;
        EXPECT_GE(x.upper, x.value) << what;
      } else {
        ++refined;
        EXPECT_NE(x.certify_status, "decided") << what;
        EXPECT_EQ(x.boxes, b.bound(k).boxes) << what << ": a bound a verdict rests on keeps its budget";
        EXPECT_EQ(x.upper, b.bound(k).upper) << what;
      }
    }
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(a.certified_conditions[i].certified(), b.certified_conditions[i].certified()) << i;
      EXPECT_EQ(a.certified_conditions[i].feasible, b.certified_conditions[i].feasible) << i;
    }
  }
  EXPECT_GE(decided, 6) << "the paper variant's M, M_inf and the tight variant's bounds were not decided";
  EXPECT_EQ(cut.runs[0].variants[0].M.certify_status, "decided");  // the paper variant: N is vacuous
  EXPECT_GE(refined, 2) << "nothing kept its budget: the test proves nothing";
  // Corollary 1 (split) has a certified k_o interval: its N and M keep their budget.
  EXPECT_TRUE(cut.runs[0].variants[2].certified_conditions[1].feasible);
  EXPECT_NE(cut.runs[0].variants[2].N.certify_status, "decided");
  EXPECT_NE(cut.runs[0].variants[2].M.certify_status, "decided");
}

TEST(CertifiedOutputs, NoCertifyCallsNothingCertified) {
  const std::string dir = test::temp_dir("certified_outputs_cli");
  const std::string base = "sweep " + certified_outputs_spec() + " --tbeta 50ms --payload 0 --budget 400 --jobs 1 --no-plots --out " + dir;
  const test::RunResult r = test::run_cli(base + " --no-certify");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("Nothing certified (--no-certify"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("Certified (with proven"), std::string::npos) << r.out;
  const json s = test::read_json(dir + "/sweep.json");
  EXPECT_FALSE(s.contains("largest_certified"));
  EXPECT_FALSE(s.at("sweep").at("certify").at("enabled").get<bool>());
  EXPECT_TRUE(s.at("largest_sampled_optimistic").at("split").at("corollary1").at("largest_tbeta_s").is_number());
  int passing = 0;
  for (const auto& [v, va] : s.at("points").at(0).at("variants").items())
    for (const auto& [c, cond] : va.at("conditions").items()) {
      EXPECT_FALSE(cond.at("certified").get<bool>()) << v << " " << c;
      EXPECT_EQ(cond.at("from"), "sampled lower bounds");
      passing += cond.at("sampled_pass").get<bool>();
    }
  EXPECT_GT(passing, 0) << "nothing passes even with the sampled bounds: the test proves nothing";
  // sweep.csv: every *_certified column is 0.
  std::istringstream csv(test::read(dir + "/sweep.csv"));
  std::string header, row, h, x;
  std::getline(csv, header), std::getline(csv, row);
  std::istringstream hs(header), rs(row);
  int columns = 0;
  while (std::getline(hs, h, ',') && std::getline(rs, x, ','))
    if (h.size() > 10 && h.compare(h.size() - 10, 10, "_certified") == 0) {
      EXPECT_EQ(x, "0") << h;
      ++columns;
    }
  EXPECT_EQ(columns, 12);
  // Other certification options are another sweep: a resume with them is refused.
  const test::RunResult other = test::run_cli(base + " --resume");
  EXPECT_EQ(other.exit_code, 2) << other.out;
  EXPECT_NE(other.out.find("differs in: certify"), std::string::npos) << other.out;
  for (const char* cmd : {"sweep", "report"}) {
    const test::RunResult help = test::run_cli(std::string(cmd) + " --help");
    for (const char* opt : {"--tol", "--certify-budget", "--certify-seconds", "--no-certify"})
      EXPECT_NE(help.out.find(opt), std::string::npos) << cmd << " " << opt;
  }
}

TEST(CertifiedOutputs, ReportHasPerCellBoundsAndTheirPlot) {
  const std::string path = certified_outputs_spec();
  const Spec spec = load_spec(path);
  ReportOptions o;
  o.budget = 400;
  o.certify_options.max_boxes = 1000;
  o.command_line = "cdcsynth report (test)";
  o.date = "2000-01-01T00:00:00Z";
  o.spec_sha256 = sha256_file(path);
  const std::string dir = test::temp_dir("certified_outputs_report");
  write_report(spec, o, dir);
  const json j = test::read_json(dir + "/report.json");
  const json& run = j.at("analysis").at("runs").at(0);
  for (const char* k : {"N", "M"}) {
    const json& b = run.at("variants").at("split").at("bounds").at(k);
    const json& cells = b.at("cells");
    const size_t n = cells.at("t_lo_s").size();
    ASSERT_GT(n, 1u) << k;
    double largest = 0;
    for (const char* col : {"sample", "t_hi_s", "lower", "upper"}) EXPECT_EQ(cells.at(col).size(), n) << k << " " << col;
    for (size_t i = 0; i < n; ++i) {
      EXPECT_LE(cells.at("lower")[i].get<double>(), cells.at("upper")[i].get<double>()) << k << " cell " << i;
      largest = std::max(largest, cells.at("upper")[i].get<double>());
    }
    // The worst cell is the one that decides the bound, and the sampled value is attained in a cell.
    EXPECT_EQ(b.at("worst_cell").at("upper").get<double>(), largest) << k;
    EXPECT_LE(largest, b.at("upper").get<double>()) << k;
    double attained = 0;
    for (const json& l : cells.at("lower")) attained = std::max(attained, l.get<double>());
    EXPECT_EQ(attained, b.at("value").get<double>()) << k;
  }
  bool drawn = false;
  for (const json& p : j.at("plots"))
    if (p.at("section") == "cells") {
      drawn = true;
      EXPECT_TRUE(fs::exists(fs::path(dir) / p.at("file").get<std::string>())) << p.dump();
    }
  EXPECT_TRUE(drawn) << "no per-cell figure";
  const std::string md = test::read(dir + "/report.md");
  EXPECT_NE(md.find("cells_tbeta"), std::string::npos);
  EXPECT_NE(md.find("worst cell"), std::string::npos);
  EXPECT_NE(md.find("What the sampled bounds would allow"), std::string::npos);
  EXPECT_NE(md.find("upper (proven)"), std::string::npos);
}

}  // namespace
}  // namespace cdcsynth
