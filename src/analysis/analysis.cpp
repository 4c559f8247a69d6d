#include "cdcsynth/analysis/analysis.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "cdcsynth/control/trajectory.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {
namespace {

// The four bounds of a variant, in the order tasks and bounds are laid out.
constexpr BoundKind kKinds[4] = {BoundKind::N, BoundKind::M, BoundKind::N_inf, BoundKind::M_inf};

// The start of the motion with the run's gains: e(t0), e'(t0) and s(t0) = e'(t0) + K_v e(t0).
InitialState initial_state(const RunInputs& in, const ProposedGains& gains) {
  const auto traj = make_trajectory(in.trajectory, in.dof());
  const TrajectoryPoint d = traj->at(0.0);
  InitialState st;
  st.e = in.initial_q ? VecN(*in.initial_q - d.q) : VecN::Zero(in.dof());
  st.edot = in.initial_qd ? VecN(*in.initial_qd - d.qd) : VecN::Zero(in.dof());
  st.s = st.edot + gains.kv.cwiseProduct(st.e);  // (4) at t0, the integral is zero
  return st;
}

void validate(const RunInputs& in, const std::vector<double>& tbeta, long budget) {
  const ProposedGains& g = in.gains;
  if (!(g.gamma > 0)) throw InputError("gamma", "must be > 0 rad/s (the bound on ||s|| to certify)");
  if (!(g.delta >= 0)) throw InputError("delta", "must be >= 0 rad/s (the boundary-layer width)");
  if (!(g.ks > 0)) throw InputError("ks", "must be > 0 1/s");
  if (!(g.ko >= 0)) throw InputError("ko", "must be >= 0 rad/s^2");
  if (g.kv.size() != in.dof() || g.kp.size() != in.dof())
    throw InputError("gains", "kv and kp need one entry per joint");
  const double ta = in.sampling.talpha;
  for (double tb : tbeta) tick_period(tb, ta, "--tbeta");  // the spec's own were checked when it was loaded
  const UncertaintySet& u = *in.uncertainty;
  if (!(u.payload_min >= 0 && u.payload_max >= u.payload_min))
    throw InputError("payload", "the range must satisfy 0 <= min <= max kg");
  if (budget < 100) throw InputError("budget", "must be at least 100 evaluations");
}

// For each bound (in `bounds`' order: per T_beta, per variant, N, M, N_inf, M_inf), why no
// upper bound of it can change a verdict or a k_o interval, or "" when one can: every result
// that rests on it has an empty interval already with the sampled lower bounds. The
// conditions only tighten as N or M grow ((39), (48), (60), (69): the lower side grows with
// N, the upper side falls with M, and the corollaries need M < 1), so the upper bounds leave
// them empty too. The paper variant included: its N and N_inf are vacuous (astronomically
// large), so its M and M_inf are decided whenever the spec's gains leave no k_o, and then get
// "not certified within the decided budget, with the reason" (issue 11 §6) unless --certify-all.
// A variant with a non-finite sampled bound is left alone.
std::vector<std::string> decided_bounds(const AnalysisResult& r, const std::vector<BoundResult>& bounds) {
  std::vector<std::string> why(bounds.size());
  size_t k = 0;
  for (const TbetaAnalysis& run : r.runs)
    for (const VariantAnalysis& va : run.variants) {
      const BoundResult* b = &bounds[k];
      bool finite = true;
      for (int j = 0; j < 4; ++j) finite = finite && std::isfinite(b[j].value);
      if (finite) {
        const auto c = gain_conditions(b[0].value, b[1].value, b[2].value, b[3].value,
                                       b[0].vacuous || b[2].vacuous, r.gains, r.rho, va.variant, va.ball,
                                       va.box, r.start);
        for (int j = 0; j < 4; ++j) {
          std::string because;
          bool any = false, all_empty = true;
          for (int i = 0; i < 4; ++i) {
            const ResultInfo& info = result_info(i);
            if (info.n_bound != kKinds[j] && info.m_bound != kKinds[j]) continue;
            any = true;
            all_empty = all_empty && !c[i].feasible;
            because += (because.empty() ? "" : " and ") + c[i].label;
          }
          if (any && all_empty) why[k + j] = because;
        }
      }
      k += 4;
    }
  return why;
}

// Certified upper bounds for every bound that is not vacuous, from its sampled value; a box
// centre that beats the sampled value replaces it (value and argmax stay an attained pair).
// A decided bound (decided_bounds) gets certify_options.decided_fraction of the budget.
void certify_results(const std::vector<BoundTask>& tasks, std::vector<BoundResult>& bounds,
                     const std::vector<std::string>& decided, const AnalysisOptions& opt,
                     const std::function<void()>& on_done) {
  std::vector<BoundTask> todo;
  std::vector<double> lowers;
  std::vector<size_t> index;
  std::vector<CertifyOptions> options;
  const double share = std::clamp(opt.certify_options.decided_fraction, 0.0, 1.0);
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (bounds[i].vacuous || !std::isfinite(bounds[i].value)) {
      bounds[i].certify_status = "vacuous";
      if (on_done) on_done();  // nothing to prove: done at once
      continue;
    }
    todo.push_back(tasks[i]);
    lowers.push_back(bounds[i].value);
    index.push_back(i);
    CertifyOptions o = opt.certify_options;
    if (!decided[i].empty() && share < 1) {
      o.max_boxes = std::max(1L, std::lround(static_cast<double>(o.max_boxes) * share));
      o.max_seconds *= share;
      // The second-order form closes a bound's last percent near its lower bound, at about three
      // times a first-order box; a decided bound's last percent changes nothing (puma560's default
      // analyze: 49.5 -> 34.6 s; docs/analysis.md §4a, "Decided bounds").
      o.second_order = o.second_order && o.decided_second_order;
    }
    options.push_back(o);
  }
  const std::vector<CertifiedBound> done = certify_bounds(todo, lowers, options, opt.threads, on_done);
  for (size_t j = 0; j < done.size(); ++j) {
    BoundResult& b = bounds[index[j]];
    CertifiedBound c = done[j];
    if (c.status == "budget" && options[j].max_boxes < opt.certify_options.max_boxes) {
      std::ostringstream o;
      o << "stopped at " << c.boxes << " boxes (" << std::lround(100 * share) << " % of the budget"
        << (options[j].second_order ? "" : ", first-order forms only") << "): "
        << decided[index[j]] << " leave no k_o already with the sampled lower bounds (their SAMPLED "
        << "intervals say why), so no upper bound can change a verdict or a k_o interval "
        << "(--certify-all: the full budget)";
      c.status = "decided";
      c.reason = o.str();
    }
    if (c.lower > b.value && !c.lower_x.empty()) {
      b.value = c.lower;
      b.argmax = argmax_of(*todo[j].problem, c.lower_x, c.lower_sample);
      b.refinement += " + certification box centre";
    }
    b.upper = std::max(c.upper, b.value);
    b.gap = b.value > 0 ? (b.upper - b.value) / b.value : (b.upper > 0 ? INFINITY : 0.0);
    b.boxes = c.boxes;
    b.certify_seconds = c.seconds;
    b.certify_status = c.status;
    b.certify_note = c.reason;
    b.cells = c.cells;
    // The sampled value is attained in its argmax's cell (the branch and bound's per-cell
    // lower bounds count only its own box centres).
    for (CellBound& cell : b.cells)
      if (cell.sample == b.argmax.sample) cell.lower = std::max(cell.lower, b.value);
  }
}

}  // namespace

AnalysisResult run_analysis(const RunInputs& in, const AnalysisOptions& opt) {
  const ProposedGains& gains = in.gains;
  AnalysisResult r;
  r.spec_path = in.spec_path;
  r.gains = gains;
  r.talpha = in.sampling.talpha;
  r.rho = in.analysis.rho;
  r.uncertainty = *in.uncertainty;
  r.controllers = in.controllers;
  r.budget = opt.budget.value_or(in.analysis.budget);
  r.seed = opt.seed.value_or(in.analysis.seed);
  const std::vector<double> tbeta = opt.tbeta.empty() ? in.sampling.tbeta : opt.tbeta;
  validate(in, tbeta, r.budget);
  r.lemma = compute_lemma(gains.kv, gains.kp, opt.kappa ? opt.kappa : in.analysis.kappa);
  r.start = initial_state(in, gains);

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<DisturbanceProblem>> problems;
  std::vector<BoundTask> tasks;
  for (double tb : tbeta) {
    problems.push_back(std::make_unique<DisturbanceProblem>(make_disturbance_problem(
        *in.robot, *in.uncertainty, in.trajectory, gains, tb, in.sampling.talpha)));
    TbetaAnalysis run{tb, {}};
    for (LemmaVariant v : opt.variants) {
      VariantAnalysis va;
      va.variant = v;
      va.ball = neighbourhood(r.lemma, v, false, gains.gamma);
      va.box = neighbourhood(r.lemma, v, true, gains.gamma);
      for (BoundKind k : kKinds) {
        BoundTask t;
        t.problem = problems.back().get();
        t.neighbourhood = (k == BoundKind::N || k == BoundKind::M) ? va.ball : va.box;
        t.gamma = gains.gamma;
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
  // Progress: each bound once sampled, and once more certified when asked.
  const long total = static_cast<long>(tasks.size()) * (opt.certify ? 2 : 1);
  std::atomic<long> done{0};
  std::function<void()> on_done;
  if (opt.progress) {
    opt.progress(0, total);
    on_done = [&] { opt.progress(++done, total); };
  }
  std::vector<BoundResult> bounds = compute_bounds(tasks, opt.threads, on_done);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.certify = opt.certify;
  r.tol = opt.certify_options.tol;
  if (opt.certify) certify_results(tasks, bounds, decided_bounds(r, bounds), opt, on_done);
  r.certify_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - r.seconds;
  size_t k = 0;
  for (TbetaAnalysis& run : r.runs)
    for (VariantAnalysis& va : run.variants) {
      va.N = bounds[k++], va.M = bounds[k++], va.N_inf = bounds[k++], va.M_inf = bounds[k++];
      const bool vacuous = va.N.vacuous || va.N_inf.vacuous;
      va.conditions = gain_conditions(va.N.value, va.M.value, va.N_inf.value, va.M_inf.value,
                                      vacuous, gains, r.rho, va.variant, va.ball, va.box, r.start);
      // The same intervals from the proven upper bounds (infinite where none was proven).
      va.certified_conditions = gain_conditions(va.N.upper, va.M.upper, va.N_inf.upper, va.M_inf.upper,
                                                vacuous, gains, r.rho, va.variant, va.ball, va.box,
                                                r.start);
    }
  return r;
}

namespace {

// The outcome of one set of conditions (certified: from the upper bounds; sampled: from the
// lower bounds).
CheckOutcome outcome_of(const AnalysisResult& r, std::array<GainCondition, 4> VariantAnalysis::*which) {
  CheckOutcome out;
  out.certified = true;
  double best_change = INFINITY;
  std::string fix, least_bad;
  double least_gap = INFINITY;
  for (const TbetaAnalysis& run : r.runs) {
    bool any = false;
    const std::string at = "T_beta = " + format_duration(run.tbeta);
    for (const VariantAnalysis& va : run.variants)
      for (const GainCondition& c : va.*which) {
        const std::string name = c.label + " (" + to_string(va.variant) + ")";
        if (c.certified()) {
          any = true;
          out.certified_by.push_back(at + ": " + name);
          out.certified_results.push_back(c.result);
          continue;
        }
        if (!result_in_family(c.result, r.controllers)) continue;  // a fix for a controller the spec does not run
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

// Why a result that holds with the sampled bounds fails with the certified ones, e.g.
// "the certified lower end N(1+Delta/gamma) = 10.3 rad/s^2 is 3 % above k_o".
std::string plausible_because(const AnalysisResult& r) {
  for (const TbetaAnalysis& run : r.runs)
    for (const VariantAnalysis& va : run.variants)
      for (size_t i = 0; i < 4; ++i) {
        const GainCondition& s = va.conditions[i];
        const GainCondition& c = va.certified_conditions[i];
        if (!s.certified() || c.certified()) continue;
        const BoundResult& n = va.bound(result_info(s.result).n_bound);
        const BoundResult& m = va.bound(result_info(s.result).m_bound);
        std::ostringstream o;
        o.precision(4);
        o << s.label << " (" << to_string(va.variant) << ") at T_beta = " << format_duration(run.tbeta)
          << " holds with the sampled bounds; with the certified upper bounds ";
        if (!std::isfinite(n.upper) || !std::isfinite(m.upper)) {
          o << "it cannot be decided: no upper bound of " << (std::isfinite(n.upper) ? to_string(m.kind) : to_string(n.kind))
            << " was proven (" << (std::isfinite(n.upper) ? m.certify_status : n.certify_status) << ")";
        } else if (r.gains.ko <= c.lower) {
          o << "its lower end is " << c.lower << " rad/s^2, " << 100 * (c.lower / r.gains.ko - 1)
            << " % above k_o = " << r.gains.ko << " rad/s^2 (upper bound of " << to_string(n.kind) << " "
            << 100 * n.gap << " % above its lower bound, of " << to_string(m.kind) << " " << 100 * m.gap << " %)";
        } else if (c.upper && r.gains.ko >= *c.upper) {
          o << "its upper end is " << *c.upper << " rad/s^2, below k_o = " << r.gains.ko << " rad/s^2 (upper bound of "
            << to_string(m.kind) << " " << 100 * m.gap << " % above its lower bound)";
        } else {
          o << "its interval is empty: " << c.empty_because;
        }
        return o.str();
      }
  return "";
}

}  // namespace

CheckOutcome check_outcome(const AnalysisResult& r) {
  const CheckOutcome sampled = outcome_of(r, &VariantAnalysis::conditions);
  if (!r.certify) {
    // No upper bounds: the sampled verdict, marked as not proven (callers print it so).
    CheckOutcome out = sampled;
    out.proven = false;
    out.sampled_pass = sampled.certified;
    out.plausible = std::string("no upper bounds were computed (--no-certify); the sampled bounds ") +
                    (sampled.certified ? "pass" : "fail too");
    return out;
  }
  CheckOutcome out = outcome_of(r, &VariantAnalysis::certified_conditions);
  out.proven = true;
  out.sampled_pass = sampled.certified;
  if (!out.certified && sampled.certified) out.plausible = "plausible, not certified: " + plausible_because(r);
  return out;
}

}  // namespace cdcsynth
