#include "cdcsynth/analysis/analysis.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {
namespace {

void validate(const Spec& spec, const std::vector<double>& tbeta, long budget) {
  const ProposedGains& g = spec.gains;
  if (!(g.gamma > 0)) throw InputError("gamma", "must be > 0 rad/s (the bound on ||s|| to certify)");
  if (!(g.delta >= 0)) throw InputError("delta", "must be >= 0 rad/s (the boundary-layer width)");
  if (!(g.ks > 0)) throw InputError("ks", "must be > 0 1/s");
  if (!(g.ko >= 0)) throw InputError("ko", "must be >= 0 rad/s^2");
  if (g.kv.size() != spec.dof() || g.kp.size() != spec.dof())
    throw InputError("gains", "kv and kp need one entry per joint");
  const double ta = spec.sampling.talpha;
  for (double tb : tbeta) tick_period(tb, ta, "--tbeta");  // the spec's own were checked when it was loaded
  const UncertaintySet& u = spec.uncertainty;
  if (!(u.payload_min >= 0 && u.payload_max >= u.payload_min))
    throw InputError("payload", "the range must satisfy 0 <= min <= max kg");
  if (budget < 100) throw InputError("budget", "must be at least 100 evaluations");
}

}  // namespace

AnalysisResult run_analysis(const Spec& spec, const AnalysisOptions& opt) {
  AnalysisResult r;
  r.spec_path = spec.path;
  r.gains = spec.gains;
  r.talpha = spec.sampling.talpha;
  r.rho = spec.analysis.rho;
  r.uncertainty = spec.uncertainty;
  r.budget = opt.budget.value_or(spec.analysis.budget);
  r.seed = opt.seed.value_or(spec.analysis.seed);
  const std::vector<double> tbeta = opt.tbeta.empty() ? spec.sampling.tbeta : opt.tbeta;
  validate(spec, tbeta, r.budget);
  r.lemma = compute_lemma(spec.gains.kv, spec.gains.kp, opt.kappa ? opt.kappa : spec.analysis.kappa);
  r.start = initial_state(spec);

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<DisturbanceProblem>> problems;
  std::vector<BoundTask> tasks;
  const BoundKind kinds[4] = {BoundKind::N, BoundKind::M, BoundKind::N_inf, BoundKind::M_inf};
  for (double tb : tbeta) {
    problems.push_back(std::make_unique<DisturbanceProblem>(make_disturbance_problem(spec, spec.gains, tb)));
    TbetaAnalysis run{tb, {}};
    for (LemmaVariant v : opt.variants) {
      VariantAnalysis va;
      va.variant = v;
      va.ball = neighbourhood(r.lemma, v, false, spec.gains.gamma);
      va.box = neighbourhood(r.lemma, v, true, spec.gains.gamma);
      for (BoundKind k : kinds) {
        BoundTask t;
        t.problem = problems.back().get();
        t.neighbourhood = (k == BoundKind::N || k == BoundKind::M) ? va.ball : va.box;
        t.gamma = spec.gains.gamma;
        t.kind = k;
        t.budget = v == LemmaVariant::Paper
                       ? std::max(100L, static_cast<long>(r.budget * opt.paper_budget_fraction))
                       : r.budget;
        t.seed = r.seed;
        tasks.push_back(t);
      }
      run.variants.push_back(va);
    }
    r.runs.push_back(run);
  }
  const std::vector<BoundResult> bounds = compute_bounds(tasks, opt.threads);
  size_t k = 0;
  for (TbetaAnalysis& run : r.runs)
    for (VariantAnalysis& va : run.variants) {
      va.N = bounds[k++], va.M = bounds[k++], va.N_inf = bounds[k++], va.M_inf = bounds[k++];
      va.conditions = gain_conditions(va.N.value, va.M.value, va.N_inf.value, va.M_inf.value,
                                      va.N.vacuous || va.N_inf.vacuous, spec.gains, r.rho,
                                      va.variant, va.ball, va.box, r.start);
    }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

CheckOutcome check_outcome(const AnalysisResult& r) {
  CheckOutcome out;
  out.certified = true;
  double best_change = INFINITY;
  std::string fix, least_bad;
  double least_gap = INFINITY;
  for (const TbetaAnalysis& run : r.runs) {
    bool any = false;
    const std::string at = "T_beta = " + format_duration(run.tbeta);
    for (const VariantAnalysis& va : run.variants)
      for (const GainCondition& c : va.conditions) {
        const std::string name = c.label + " (" + to_string(va.variant) + ")";
        if (c.certified()) {
          any = true;
          out.certified_by.push_back(at + ": " + name);
          continue;
        }
        std::ostringstream o;
        o.precision(4);
        if (c.feasible && c.initial_ok) {
          // The smallest relative change of k_o that would enter the interval.
          const bool low = r.gains.ko <= c.lower;
          const double target = low ? c.lower : *c.upper;
          const double change = std::fabs(target / std::max(r.gains.ko, 1e-300) - 1.0);
          if (change < best_change) {
            best_change = change;
            o << "k_o must " << (low ? "exceed " : "be below ") << target << " rad/s^2 for " << name
              << " at " << at;
            fix = o.str();
          }
        } else if (!c.feasible) {
          const double gap = c.upper ? c.lower / *c.upper : INFINITY;
          if (gap < least_gap || least_bad.empty()) {
            least_gap = gap;
            o << "no k_o is certified by " << name << " at " << at << ": " << c.empty_because
              << " (lower T_beta, Delta/gamma or the uncertainty, or raise k_s)";
            least_bad = o.str();
          }
        }
      }
    if (!any) out.certified = false;
  }
  if (!out.certified)
    out.nearest_fix = !fix.empty() ? fix
                      : !least_bad.empty() ? least_bad
                                           : "the initial state violates every result's initial condition";
  return out;
}

}  // namespace cdcsynth
