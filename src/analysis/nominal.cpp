// The bounds at the nominal point and what would change them (nominal.hpp; docs/analysis.md
// section 6). Only the public analysis API: every number is a run_analysis of
// the run with its gains, robot or uncertainty set changed (RunInputs).
#include "cdcsynth/analysis/nominal.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "cdcsynth/io/parallel.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {
namespace {

bool has_armature(const RobotDescription& r) {
  for (const Body& b : r.bodies)
    if (b.armature != 0.0) return true;
  return false;
}

NominalRun run_at(const RunInputs& nominal, AnalysisOptions opt, double tbeta, std::string what) {
  opt.tbeta = {tbeta};
  opt.certify = false;  // a failure is proven by the attained (lower) values; no upper bound needed
  opt.progress = nullptr;  // the caller's progress counts its own analysis only
  NominalRun run;
  run.what = std::move(what);
  run.gamma = nominal.gains.gamma;
  run.tbeta = tbeta;
  run.armature = has_armature(*nominal.robot);
  run.analysis = run_analysis(nominal, opt);
  return run;
}

// The smaller T_beta tried: factor x T_beta as a whole number (>= 1) of T_alpha periods.
double smaller_tbeta(double tbeta, double talpha, double factor) {
  const double ticks = std::max(1.0, std::round(factor * tbeta / talpha));
  return ticks * talpha;
}

}  // namespace

UncertaintySet nominal_uncertainty(const UncertaintySet& set) {
  UncertaintySet u = set;
  u.parameters.clear();         // relative errors all 0
  u.payload_max = u.payload_min;  // the range's lower end (0 kg usually)
  return u;
}

DecidingValue deciding_value(const VariantAnalysis& va, Result result, const ProposedGains& g, double rho) {
  const ResultInfo& info = result_info(result);
  const BoundResult& n = info.infinity_norm ? va.N_inf : va.N;
  const BoundResult& m = info.infinity_norm ? va.M_inf : va.M;
  const std::string suffix = info.infinity_norm ? "_inf" : "";
  if (!info.theorem) return {"M" + suffix, m.value};  // (48), (69): empty iff M >= 1
  // (39), (60): N(1+Delta/gamma) < k_o < (k_s-rho)(Delta+gamma)/M is empty iff this ratio >= 1.
  const double upper_side = (g.ks - rho) * (g.delta + g.gamma);
  const double lower_side = n.value * (1.0 + g.delta / g.gamma);
  const double ratio = upper_side > 0 ? lower_side * m.value / upper_side : INFINITY;
  return {"N" + suffix + "(1+Delta/gamma)M" + suffix + "/((k_s-rho)(Delta+gamma))", ratio};
}

NominalCheck nominal_check(const RunInputs& inputs, const AnalysisOptions& analysis,
                           const NominalOptions& options) {
  NominalCheck out;
  const UncertaintySet point = nominal_uncertainty(*inputs.uncertainty);
  RunInputs nominal = inputs;
  nominal.uncertainty = &point;
  out.payload = point.payload_min;
  const std::vector<double> tbetas = analysis.tbeta.empty() ? inputs.sampling.tbeta : analysis.tbeta;
  for (double tb : tbetas) {
    out.runs.push_back(run_at(nominal, analysis, tb, "as analysed"));
    bool all_empty = true;
    for (const VariantAnalysis& va : out.runs.back().analysis.runs.at(0).variants)
      for (const GainCondition& c : va.conditions) {
        if (c.feasible) {
          all_empty = false;
          continue;
        }
        out.failures.push_back({tb, va.variant, c.result, c.empty_because});
      }
    if (all_empty && !out.none_possible) {
      out.none_possible = true;
      out.none_possible_tbeta = tb;
    }
  }
  if (out.failures.empty() || !options.what_if) return out;

  // What would change it, at the first T_beta with a failure, for the variants failing there.
  const double tb = out.failures.front().tbeta;
  AnalysisOptions opt = analysis;
  opt.variants.clear();
  // Not the paper variant: its neighbourhood covers every configuration whatever gamma and
  // T_beta are (its N is vacuous, its M a maximum over all configurations), so the changes
  // below would only repeat it.
  for (const NominalFailure& f : out.failures)
    if (f.tbeta == tb && variant_info(f.variant).rigorous &&
        std::find(opt.variants.begin(), opt.variants.end(), f.variant) == opt.variants.end())
      opt.variants.push_back(f.variant);
  if (opt.variants.empty()) return out;
  struct Change {
    RunInputs inputs;  // the nominal inputs with one thing changed
    double tbeta;
    std::string what;
  };
  std::vector<Change> changes;
  {
    RunInputs s = nominal;
    s.gains.gamma *= options.gamma_factor;
    std::string what = "at gamma = " + format_number(s.gains.gamma, 4) + " rad/s";
    changes.push_back({s, tb, std::move(what)});
  }
  const double small = smaller_tbeta(tb, inputs.sampling.talpha, options.tbeta_factor);
  if (small < tb) changes.push_back({nominal, small, "at T_beta = " + format_duration(small)});
  std::optional<RobotDescription> bare;  // the robot without its armature; outlives the runs below
  if (options.toggle_armature && has_armature(*nominal.robot)) {
    bare = *nominal.robot;
    for (Body& b : bare->bodies) b.armature = 0.0;
    RunInputs s = nominal;
    s.robot = &*bare;
    changes.push_back({s, tb, "without the armature"});
  }
  // The changes are independent analyses of a few bounds each (one variant: 4 bounds of
  // unequal cost). One after the other, threads idle at the end of each; side by side they
  // stay busy until the last bound (bench/analysis_bench.cpp: nominal_check against
  // nominal_check_serial_changes). At most `threads` run at once, as asked: `outer` changes
  // side by side, each with threads / outer workers; --threads 1 stays serial. Every bound is
  // a function of its task alone: the numbers do not change.
  const int threads = std::max(1, analysis.threads);
  const int outer = std::min(threads, static_cast<int>(changes.size()));
  opt.threads = std::max(1, threads / outer);
  out.what_if.resize(changes.size());
  parallel_for(changes.size(), outer, [&](size_t i) {
    out.what_if[i] = run_at(changes[i].inputs, opt, changes[i].tbeta, changes[i].what);
  });
  return out;
}

}  // namespace cdcsynth
