// synthesize(): the search (synthesis.cpp), then the verification that makes an answer
// reportable (docs/synthesis.md, section 4): the outer gains rounded, a fresh run_analysis
// with the full budget gives the bounds FOR THOSE GAINS, (Delta, k_o) are chosen from them
// in closed form and rounded up, a second fresh run_analysis of the complete set must
// reproduce the same bounds and certify the named result at every T_beta, and every
// uncertainty corner is simulated against the torque limits. A failure sends the search
// back (bounds inflated to the full budget's, or the offending corners added).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "cdcsynth/studies/synthesis.hpp"
#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"
#include "synthesis_search.hpp"

namespace cdcsynth {

const char* to_string(SynthObjective o) {
  switch (o) {
    case SynthObjective::Bound: return "bound";
    case SynthObjective::Torque: return "torque";
    default: return "ko";
  }
}

SynthObjective parse_objective(const std::string& t) {
  if (t == "bound") return SynthObjective::Bound;
  if (t == "torque") return SynthObjective::Torque;
  if (t == "ko") return SynthObjective::Ko;
  throw InputError("--objective", "'" + t + "' is not one of bound, torque, ko");
}

const char* to_string(Gain g) {
  static const char* names[kGainCount] = {"kv", "kp", "ks", "ko", "gamma", "delta"};
  return names[static_cast<int>(g)];
}

namespace synth {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string num(double v, int digits = 4) { return format_number(v, digits); }

// The bounds the final choice rests on: the proven upper bounds when the analysis computed
// them (infinite where none was proven), else the sampled lower bounds.
std::vector<RawBounds> raw_of(const AnalysisResult& a) {
  std::vector<RawBounds> out;
  for (const TbetaAnalysis& run : a.runs) {
    const VariantAnalysis& v = run.variants.front();
    if (a.certify) out.push_back({v.N.upper, v.M.upper, v.N_inf.upper, v.M_inf.upper});
    else out.push_back({v.N.value, v.M.value, v.N_inf.value, v.M_inf.value});
  }
  return out;
}

// The rounded (Delta, k_o) of a feasible closed-form choice: Delta up, then k_o up from the
// lower side at that Delta, Delta raised by one last-digit step while the margin fails.
bool round_inner(const Searcher& s, const SynthesisOptions& o, Result result, ProposedGains& g,
                 const ResultBounds& b, InnerChoice& choice) {
  const bool vary_delta = o.vary[static_cast<int>(Gain::Delta)], vary_ko = o.vary[static_cast<int>(Gain::Ko)];
  double delta = vary_delta ? round_sig(choice.delta, o.round_digits, +1) : g.delta;
  for (int k = 0; k < 40; ++k) {
    InnerProblem p = s.inner_problem(result, g, 0.0);
    p.fixed_delta = delta;
    InnerChoice c = choose_delta_ko(p, b);  // k_o = F x lower side at this Delta (or the fixed one)
    if (vary_ko) {
      p.fixed_ko = round_sig(c.ko, o.round_digits, +1);
      c = choose_delta_ko(p, b);
    }
    if (c.feasible) {
      g.delta = c.delta, g.ko = c.ko, choice = c;
      return true;
    }
    if (!vary_delta || o.round_digits <= 0) break;
    delta += std::pow(10.0, std::floor(std::log10(delta)) - o.round_digits + 1);
  }
  return false;
}

std::vector<CornerRun> simulate_all(const Spec& spec, const SynthesisOptions& o, const Searcher& s,
                                    const ProposedGains& g, Result result) {
  std::vector<CornerRun> all;
  for (double tb : s.tbeta()) {
    std::vector<CornerRun> runs = simulate_corners(run_inputs(spec), g, result_info(result).controller, tb, s.corners(), o.threads);
    all.insert(all.end(), runs.begin(), runs.end());
  }
  return all;
}

// What the best infeasible candidate would need, in the bounds' own terms.
std::string what_would_help(const Evaluation& e, const Spec& spec, const SynthesisOptions& o) {
  if (!e.result || e.raw.empty()) return "";
  const ResultInfo& info = result_info(*e.result);
  const bool theorem = info.theorem;
  double N = 0, M = 0;
  for (const RawBounds& r : e.raw) N = std::max(N, at(r, info.n_bound)), M = std::max(M, at(r, info.m_bound));
  const double K = o.margin / spec.sampling.talpha - e.gains.ks;
  std::ostringstream w;
  w.precision(4);
  if (!theorem && K > 0 && M < 1) {
    const double m_needed = 1.0 - o.ko_factor * N / (e.gains.gamma * K);
    w << "with these gains the margin needs F N/(gamma (1-M)) < m/T_alpha - k_s = " << K << " 1/s, i.e. M <= "
      << m_needed << " (M = " << M << ")";
    if (m_needed > 0 && M > m_needed) w << ", or N <= " << e.gains.gamma * K * (1 - M) / o.ko_factor << " rad/s^2 (N = " << N << ")";
  }
  if (theorem && N > 0) {  // F b < u  <=>  M < (k_s - rho) gamma / (F N)
    w << "the theorem's interval needs M < (k_s - rho) gamma / (F N) = "
      << (e.gains.ks - spec.analysis.rho) * e.gains.gamma / (o.ko_factor * N) << " (M = " << M
      << "), and k_s is held below m/T_alpha - k_o/Delta by the margin";
  }
  return w.str();
}

}  // namespace
}  // namespace synth

SynthesisResult synthesize(const Spec& spec, const SynthesisOptions& options) {
  using namespace synth;
  const auto t0 = Clock::now();
  SynthesisResult out;
  out.spec_path = spec.path;
  out.torque_limits = spec.robot.torque_limit;
  out.options = options;
  out.options.progress = nullptr;
  auto say = [&](const std::string& line) {
    out.log.push_back(line);
    if (options.progress) options.progress(line);
  };
  SynthesisOptions o = options;
  o.progress = [&](const std::string& line) { say(line); };
  Searcher s(spec, o);

  Outer start{spec.gains.kv.maxCoeff(), spec.gains.kp.maxCoeff(), spec.gains.ks, spec.gains.gamma, 0.0};
  s.search(s.encode(start), true);
  if (o.per_joint && s.best()) {
    // Per-joint K_v, K_p about the best scalar set, from scales of 1: COBYLA evaluates that
    // start first and the search keeps the best, so the result is at least as good.
    say("synth: per-joint K_v, K_p about the best scalar set");
    s.per_joint_about(s.best()->x);
    s.search(s.encode(s.best()->x), false);
  }
  out.seconds_search = since(t0);

  AnalysisOptions ao;
  ao.tbeta = s.tbeta();
  ao.variants = {o.variant};
  ao.budget = o.final_budget;
  ao.threads = o.threads;
  ao.certify = o.certify;  // the verification proves upper bounds; (Delta, k_o) are chosen from them
  ao.certify_options = o.certify_options;
  // Every bound to its full budget: (Delta, k_o) are chosen from these upper bounds after the
  // analysis, which runs with placeholders for them, so a bound "decided" at the placeholders
  // (run_analysis: no k_o for them) may still be the one a chosen Delta rests on. With a
  // tenth of the budget for such bounds the paper3dof 0-0.3 kg synth answered k_o = 250
  // instead of 69.4 rad/s^2.
  ao.certify_options.decided_fraction = 1.0;
  for (int round = 1; round <= 4; ++round) {
    out.search_rounds = round;
    const Evaluation best = *s.best();
    if (!best.feasible()) break;
    const auto tv = Clock::now();
    Outer x = best.x;
    for (double* v : {&x.kv, &x.kp, &x.ks, &x.gamma}) *v = round_sig(*v, o.round_digits, 0);
    RunInputs trial = run_inputs(spec);  // the candidate's gains, the spec's everything else
    trial.gains = s.gains_at(x);
    trial.gains.delta = best.gains.delta, trial.gains.ko = best.gains.ko;  // placeholders: the bounds ignore them
    say("synth: verifying with the full budget (" + std::to_string(o.final_budget.value_or(spec.analysis.budget)) +
        " evaluations per bound)");
    const AnalysisResult first = run_analysis(trial, ao);
    const std::vector<RawBounds> full = raw_of(first);
    const double keep_n = s.inflation_N(), keep_m = s.inflation_M();
    s.set_inflation(1, 1);
    s.restrict_result(best.result);  // verify the result the search chose, not a worse fallback
    Evaluation ev = s.assess(x, full, false);
    s.restrict_result(std::nullopt);
    const std::array<ResultBounds, 4> full_bounds = s.result_bounds(full);
    s.set_inflation(keep_n, keep_m);
    ProposedGains g = ev.gains;
    InnerChoice choice = ev.choice;
    const bool ok = ev.choice.feasible && round_inner(s, o, *ev.result, g, full_bounds[index(*ev.result)], choice);
    out.seconds_verify += since(tv);
    if (!ok && ao.certify) {
      bool proven = true;
      const ResultInfo& info = result_info(*best.result);
      for (const RawBounds& r : full) proven = proven && std::isfinite(at(r, info.n_bound)) && std::isfinite(at(r, info.m_bound));
      if (!proven) {  // scaling the search's bounds cannot help: no upper bound was proven
        out.blocking = "not certified: no upper bound of " + std::string(to_string(info.n_bound)) + ", " + to_string(info.m_bound) +
                       " was proven within the certification budget (--certify-budget) at every T_beta";
        say("synth: " + out.blocking);
        out.gains = best.gains, out.result = info.result, out.choice = best.choice;
        for (const RawBounds& r : full) out.N.push_back(at(r, info.n_bound)), out.M.push_back(at(r, info.m_bound));
        out.bounds_verified = true;
        break;
      }
    }
    if (!ok) {  // the full budget found larger bounds: search again with the search's bounds scaled up
      double rn = keep_n, rm = keep_m;
      for (size_t j = 0; j < full.size(); ++j)
        for (BoundKind k : {BoundKind::N, BoundKind::M, BoundKind::N_inf, BoundKind::M_inf}) {
          const bool is_n = k == BoundKind::N || k == BoundKind::N_inf;  // N scales with rn, M with rm
          double& r = is_n ? rn : rm;
          const double keep = is_n ? keep_n : keep_m;
          if (at(best.raw[j], k) > 0 && std::isfinite(at(full[j], k))) r = std::max(r, keep * at(full[j], k) / at(best.raw[j], k));
        }
      say("synth: the full budget's bounds are larger (" + ev.blocking + "); searching again with N x " + num(rn) +
          ", M x " + num(rm));
      s.set_inflation(rn * 1.001, rm * 1.0001);
      s.forget_best();
      s.search(s.encode(x), false);
      continue;
    }
    trial.gains = g;
    const auto tf = Clock::now();
    out.verification = run_analysis(trial, ao);  // the fresh analysis of the final set
    out.seconds_verify += since(tf);
    if (raw_of(out.verification) != full)
      throw NumericalError("synth: the verification's bounds differ from those the gains were chosen from "
                           "(the bounds should not depend on k_o and Delta)");
    out.check = check_outcome(out.verification);
    out.certified = o.certify;
    out.sampled_pass = true;
    for (const TbetaAnalysis& run : out.verification.runs) {
      out.certified = out.certified && run.variants.front().certified_conditions[index(*ev.result)].certified();
      out.sampled_pass = out.sampled_pass && run.variants.front().conditions[index(*ev.result)].certified();
    }
    out.gains = g;
    out.result = ev.result;
    const ResultInfo& info = result_info(*ev.result);
    out.choice = choice;
    for (const RawBounds& r : full)
      out.N.push_back(at(r, info.n_bound)), out.M.push_back(at(r, info.m_bound));
    const LemmaConstants lemma = compute_lemma(g.kv, g.kp, spec.analysis.kappa);
    out.bound = guaranteed_bound(neighbourhood(lemma, o.variant, info.infinity_norm, g.gamma));
    out.objective = o.objective == SynthObjective::Bound ? out.bound.state : g.ko;
    if (o.simulate) {
      const auto ts = Clock::now();
      out.corners = simulate_all(spec, o, s, g, *ev.result);
      out.seconds_simulate += since(ts);
      out.torque_checked = true;
      out.torque_ok = true;
      double peak = 0;
      std::vector<int> failing;
      for (size_t k = 0; k < out.corners.size(); ++k) {
        const CornerRun& c = out.corners[k];
        bool bad = c.diverged;
        const std::vector<double>& tau = c.metrics.tau_max_per_joint;
        for (size_t i = 0; i < tau.size(); ++i) {
          peak = std::max(peak, tau[i]);
          bad = bad || tau[i] > spec.robot.torque_limit[i];
        }
        if (bad) failing.push_back(static_cast<int>(k % s.corners().size()));
      }
      if (o.objective == SynthObjective::Torque) out.objective = peak;
      if (!failing.empty()) {
        out.torque_ok = false;
        std::vector<int>& active = s.active_corners();
        bool added = false;
        for (int k : failing)
          if (std::find(active.begin(), active.end(), k) == active.end()) active.push_back(k), added = true;
        if (added && round < 4) {
          say("synth: the final set exceeds a torque limit at a corner the search did not simulate; adding it");
          s.forget_best();
          s.search(s.encode(x), false);
          continue;
        }
        out.blocking = "torque limits: the best certified set exceeds a limit at " + std::to_string(failing.size()) +
                       " corner run(s)";
      }
    }
    // With --no-certify the sampled bounds decide (and the printout says nothing is certified).
    out.feasible = (o.certify ? out.certified : out.sampled_pass) && (!out.torque_checked || out.torque_ok);
    if (o.certify && !out.certified && out.blocking.empty())
      out.blocking = "not certified by the proven upper bounds: " + out.check.nearest_fix;
    break;
  }
  if (!out.feasible && out.blocking.empty()) {
    const Evaluation& best = *s.best();
    out.gains = best.result ? best.gains : spec.gains;
    out.result = best.result;
    out.choice = best.choice;
    out.blocking = best.blocking.empty() ? "no candidate was feasible" : best.blocking;
    const std::string help = what_would_help(best, spec, o);
    if (!help.empty()) out.blocking += "; " + help;
    // No result chosen: the 2-norm bounds N, M (Theorem 1's).
    const ResultInfo& info = result_info(best.result.value_or(Result::Theorem1));
    for (const RawBounds& r : best.raw) out.N.push_back(at(r, info.n_bound)), out.M.push_back(at(r, info.m_bound));
  }
  if (!out.feasible && o.nominal) {
    // Is it these gains or any? The nominal bounds of the returned set; the smaller gamma
    // tried is the range's lower end when gamma is varied (nominal.hpp).
    say("synth: no set found; the bounds at the nominal point of the returned gains");
    RunInputs at = run_inputs(spec);
    at.gains = out.gains;
    NominalOptions no;
    const GainRange& gr = o.range[static_cast<int>(Gain::Gamma)];
    if (o.vary[static_cast<int>(Gain::Gamma)] && gr.lo < at.gains.gamma) no.gamma_factor = gr.lo / at.gains.gamma;
    AnalysisOptions nao = ao;
    nao.certify = false;
    out.nominal = std::make_shared<const NominalCheck>(nominal_check(at, nao, no));
  }
  out.objective_unit = o.objective == SynthObjective::Bound ? "(rad, rad/s)" : o.objective == SynthObjective::Torque ? "N m" : "rad/s^2";
  out.candidates = s.candidates();
  out.bound_evaluations = s.bound_evaluations();
  out.inflation_N = s.inflation_N(), out.inflation_M = s.inflation_M();
  return out;
}

namespace synth {

std::string Searcher::progress_line(const std::string& stage, const Evaluation& e) const {
  std::ostringstream o;
  o.precision(4);
  o << "synth [" << stage << "]";
  for (Gain g : outer_) {
    const double v = g == Gain::Kv ? e.x.kv : g == Gain::Kp ? e.x.kp : g == Gain::Ks ? e.x.ks : e.x.gamma;
    o << " " << to_string(g) << "=" << v;
  }
  if (e.result) {
    o << " -> " << result_info(*e.result).key << " delta=" << e.gains.delta << " ko=" << e.gains.ko;
    if (e.feasible()) o << " feasible, objective " << e.objective;
    else o << " infeasible (violation " << e.violation << ")";
  }
  if (best_) o << " | best " << (best_->feasible() ? "objective " : "violation ")
               << (best_->feasible() ? best_->objective : best_->violation);
  return o.str();
}

}  // namespace synth
}  // namespace cdcsynth
