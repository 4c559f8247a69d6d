// The outer search of the synthesis and its final verification (docs/synthesis.md).
// Outer variables: K_v, K_p (one value for every joint), k_s, gamma, each log-scaled onto
// [0, 1], plus a "layer stretch" in [0, 1] when the objective is the torque and Delta is
// free. Each candidate gets its own bounds N, M, N_inf, M_inf (reduced budget, cached by
// the bound-relevant gains), then (Delta, k_o) in closed form (synthesis_inner.cpp).
// Search: a Halton design over the unit cube, then NLopt COBYLA from its best point.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <nlopt.hpp>
#include <random>
#include <sstream>

#include "cdcsynth/studies/synthesis.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"
#include "synthesis_search.hpp"

namespace cdcsynth {
namespace synth {


namespace {

// The first `dims` coordinates of point `k` of the Halton sequence (bases 2, 3, 5, 7, 11).
std::vector<double> halton(int k, int dims) {
  static const int primes[] = {2, 3, 5, 7, 11};
  std::vector<double> u(dims);
  for (int d = 0; d < dims; ++d) {
    double f = 1, r = 0;
    for (int i = k + 1; i > 0; i /= primes[d]) f /= primes[d], r += f * (i % primes[d]);
    u[d] = r;
  }
  return u;
}

}  // namespace

double round_sig(double v, int digits, int direction) {
  if (digits <= 0 || !(v > 0) || !std::isfinite(v)) return v;
  const double scale = std::pow(10.0, digits - 1 - std::floor(std::log10(v)));
  const double x = v * scale;
  const double r = direction > 0 ? std::ceil(x - 1e-9) : direction < 0 ? std::floor(x + 1e-9) : std::round(x);
  return r / scale;
}

Searcher::Searcher(const Spec& spec, const SynthesisOptions& o) : spec_(spec), run_(run_inputs(spec)), o_(o) {
  tbeta_ = o.tbeta.empty() ? spec.sampling.tbeta : o.tbeta;
  for (Result r : o.results) allowed_[index(r)] = true;
  for (Gain g : {Gain::Kv, Gain::Kp, Gain::Ks, Gain::Gamma})
    if (o.vary[static_cast<int>(g)]) outer_.push_back(g);
  stretch_ = o.objective == SynthObjective::Torque && o.vary[static_cast<int>(Gain::Delta)];
  for (int i = 0; i < kGainCount; ++i) {
    const GainRange& r = o.range[i];
    if (!o.vary[i]) continue;
    const bool zero_ok = static_cast<Gain>(i) == Gain::Ko;
    if (!(r.hi > r.lo) || !(zero_ok ? r.lo >= 0 : r.lo > 0))
      throw InputError("--range", std::string(to_string(static_cast<Gain>(i))) + ": the range must satisfy " +
                                      (zero_ok ? "0 <= lo < hi" : "0 < lo < hi"));
  }
  const double ks_max = o.vary[static_cast<int>(Gain::Ks)] ? o.range[static_cast<int>(Gain::Ks)].hi : spec.gains.ks;
  if (ks_max * spec.sampling.talpha >= o.margin)
    throw InputError("--range", "ks must stay below margin/T_alpha = " + std::to_string(o.margin / spec.sampling.talpha) +
                                    " 1/s (the margin (k_s + k_o/Delta) T_alpha <= " + std::to_string(o.margin) + " needs it)");
  if (o.per_joint && !o.vary[static_cast<int>(Gain::Kv)] && !o.vary[static_cast<int>(Gain::Kp)])
    throw InputError("--per-joint-gains", "needs kv or kp in --vary (the gains it moves per joint)");
  corners_ = uncertainty_corners(spec);
  corner_ratio_.assign(corners_.size(), 0.0);
}

std::vector<PlantPoint> uncertainty_corners(const Spec& spec) {
  const UncertaintySet& u = spec.uncertainty;
  const int p = u.size();
  std::vector<unsigned long long> patterns;
  const unsigned long long count = p >= 63 ? ~0ULL : (1ULL << p);
  if (count <= 128) {
    for (unsigned long long b = 0; b < count; ++b) patterns.push_back(b);
  } else {  // a seeded subset: every corner of a large set is too many simulations
    std::mt19937_64 rng(spec.analysis.seed);
    for (int i = 0; i < 128; ++i) patterns.push_back(rng() & (count - 1));
  }
  std::vector<double> payloads{u.payload_min};
  if (u.payload_max > u.payload_min) payloads.push_back(u.payload_max);
  std::vector<PlantPoint> out;
  for (double m : payloads)
    for (unsigned long long b : patterns) {
      std::string signs;
      for (int k = 0; k < p; ++k) signs += (b >> k) & 1ULL ? '+' : '-';
      out.push_back(corner(u, signs, m));
    }
  return out;
}

ProposedGains Searcher::gains_at(const Outer& x) const {
  ProposedGains g = spec_.gains;
  const int n = spec_.dof();
  if (o_.vary[static_cast<int>(Gain::Kv)]) g.kv = VecN::Constant(n, x.kv);
  if (o_.vary[static_cast<int>(Gain::Kp)]) g.kp = VecN::Constant(n, x.kp);
  apply_scales(g, x);  // --per-joint-gains (synthesis_per_joint.cpp)
  if (o_.vary[static_cast<int>(Gain::Ks)]) g.ks = x.ks;
  if (o_.vary[static_cast<int>(Gain::Gamma)]) g.gamma = x.gamma;
  return g;
}

Outer Searcher::decode(const std::vector<double>& u) const {
  if (per_joint_) return decode_per_joint(u);
  Outer x{spec_.gains.kv.maxCoeff(), spec_.gains.kp.maxCoeff(), spec_.gains.ks, spec_.gains.gamma, 0.0, {}, {}};
  for (size_t d = 0; d < outer_.size(); ++d) {
    const GainRange& r = o_.range[static_cast<int>(outer_[d])];
    const double v = r.lo * std::pow(r.hi / r.lo, std::clamp(u[d], 0.0, 1.0));
    switch (outer_[d]) {
      case Gain::Kv: x.kv = v; break;
      case Gain::Kp: x.kp = v; break;
      case Gain::Ks: x.ks = v; break;
      default: x.gamma = v; break;
    }
  }
  if (stretch_) x.stretch = std::clamp(u.back(), 0.0, 1.0);
  return x;
}

std::vector<double> Searcher::encode(const Outer& x) const {
  std::vector<double> u;
  if (per_joint_) return encode_per_joint(x);
  for (Gain g : outer_) {
    const GainRange& r = o_.range[static_cast<int>(g)];
    const double v = g == Gain::Kv ? x.kv : g == Gain::Kp ? x.kp : g == Gain::Ks ? x.ks : x.gamma;
    u.push_back(std::clamp(std::log(v / r.lo) / std::log(r.hi / r.lo), 0.0, 1.0));
  }
  if (stretch_) u.push_back(x.stretch);
  return u;
}

// Bounds per T_beta: [N, M, N_inf, M_inf] for the variant's neighbourhoods of these gains.
const std::vector<RawBounds>& Searcher::bounds_for(const ProposedGains& g, long budget) {
  std::vector<double> key(g.kv.data(), g.kv.data() + g.kv.size());
  key.insert(key.end(), g.kp.data(), g.kp.data() + g.kp.size());
  key.insert(key.end(), {g.ks, g.gamma, static_cast<double>(budget)});
  const auto hit = cache_.find(key);
  if (hit != cache_.end()) return hit->second;
  const LemmaConstants& lemma = lemma_for(g.kv, g.kp);
  const Neighbourhood ball = neighbourhood(lemma, o_.variant, false, g.gamma);
  const Neighbourhood box = neighbourhood(lemma, o_.variant, true, g.gamma);
  std::vector<std::unique_ptr<DisturbanceProblem>> problems;
  std::vector<BoundTask> tasks;
  // Only the bounds an allowed result reads (its n_bound, m_bound).
  std::array<bool, 4> needed{};  // indexed by BoundKind
  for (const ResultInfo& r : result_infos())
    if (allowed_[index(r.result)])
      needed[static_cast<size_t>(r.n_bound)] = needed[static_cast<size_t>(r.m_bound)] = true;
  for (double tb : tbeta_) {
    problems.push_back(std::make_unique<DisturbanceProblem>(make_disturbance_problem(run_, g, tb)));
    for (BoundKind k : {BoundKind::N, BoundKind::M, BoundKind::N_inf, BoundKind::M_inf}) {
      if (!needed[static_cast<size_t>(k)]) continue;
      const bool is_inf = k == BoundKind::N_inf || k == BoundKind::M_inf;
      BoundTask t;
      t.problem = problems.back().get();
      t.neighbourhood = is_inf ? box : ball;
      t.gamma = g.gamma;
      t.kind = k;
      t.budget = budget;
      t.seed = spec_.analysis.seed;
      tasks.push_back(t);
    }
  }
  const std::vector<BoundResult> res = compute_bounds(tasks, o_.threads);
  std::vector<RawBounds> out(tbeta_.size(), RawBounds{{INFINITY, INFINITY, INFINITY, INFINITY}});
  size_t k = 0;
  for (size_t j = 0; j < tbeta_.size(); ++j)
    for (BoundKind kind : {BoundKind::N, BoundKind::M, BoundKind::N_inf, BoundKind::M_inf}) {
      if (!needed[static_cast<size_t>(kind)]) continue;
      at(out[j], kind) = res[k].value;
      bound_evaluations_ += res[k].evaluations;
      ++k;
    }
  return cache_.emplace(key, std::move(out)).first->second;
}

std::array<ResultBounds, 4> Searcher::result_bounds(const std::vector<RawBounds>& raw) const {
  std::array<ResultBounds, 4> b;
  for (const RawBounds& r : raw)
    for (const ResultInfo& info : result_infos()) {
      ResultBounds& to = b[index(info.result)];
      to.N.push_back(at(r, info.n_bound) * inflation_N_);
      to.M.push_back(at(r, info.m_bound) * inflation_M_);
    }
  return b;
}

InnerProblem Searcher::inner_problem(Result result, const ProposedGains& g, double stretch) const {
  InnerProblem p;
  p.theorem = result_info(result).theorem;
  p.gamma = g.gamma, p.ks = g.ks, p.rho = spec_.analysis.rho, p.talpha = spec_.sampling.talpha;
  p.margin = o_.margin, p.ko_factor = o_.ko_factor;
  p.delta_range = o_.range[static_cast<int>(Gain::Delta)];
  if (!o_.vary[static_cast<int>(Gain::Delta)]) p.fixed_delta = g.delta;
  if (!o_.vary[static_cast<int>(Gain::Ko)]) p.fixed_ko = g.ko;
  p.smallest_delta = !stretch_;
  p.delta_stretch = stretch;
  return p;
}

// kappa matters only to the paper variant's epsilon (17); for tight and split a fixed kappa
// (half the decay rate) skips the costly search of the kappa minimising epsilon.
const LemmaConstants& Searcher::lemma_for(const VecN& kv, const VecN& kp) const {
  std::vector<double> key(kv.data(), kv.data() + kv.size());
  key.insert(key.end(), kp.data(), kp.data() + kp.size());
  const auto hit = lemmas_.find(key);
  if (hit != lemmas_.end()) return hit->second;
  std::optional<double> kappa = spec_.analysis.kappa;
  if (o_.variant != LemmaVariant::Paper && !kappa) {
    double decay = INFINITY;
    for (int i = 0; i < kv.size(); ++i) {
      const double disc = kv[i] * kv[i] - 4 * kp[i];
      decay = std::min(decay, disc > 0 ? 0.5 * (kv[i] - std::sqrt(disc)) : 0.5 * kv[i]);
    }
    kappa = 0.5 * decay;
  }
  return lemmas_.emplace(key, compute_lemma(kv, kp, kappa)).first->second;
}

double Searcher::analysis_objective(Result result, const ProposedGains& g, const InnerChoice& c) const {
  if (o_.objective == SynthObjective::Bound) {
    const LemmaConstants& lemma = lemma_for(g.kv, g.kp);
    return guaranteed_bound(neighbourhood(lemma, o_.variant, result_info(result).infinity_norm, g.gamma)).state;
  }
  return std::isfinite(c.ko) ? c.ko : 1e30;  // ko, and the torque objective's ranking proxy
}

Evaluation Searcher::assess(const Outer& x, const std::vector<RawBounds>& raw, bool simulate) {
  Evaluation e;
  e.x = x;
  e.raw = raw;
  const ProposedGains base = gains_at(x);
  const std::array<ResultBounds, 4> rb = result_bounds(raw);
  for (const ResultInfo& info : result_infos()) {
    const Result r = info.result;
    if (!allowed(r) || (only_result_ && r != *only_result_)) continue;
    const InnerChoice c = choose_delta_ko(inner_problem(r, base, x.stretch), rb[index(r)]);
    ProposedGains g = base;
    g.delta = c.delta, g.ko = c.ko;
    const double obj = analysis_objective(r, g, c);
    const bool better = !e.result || (c.feasible && !e.choice.feasible) ||
                        (c.feasible == e.choice.feasible && (c.feasible ? obj < e.objective : c.violation < e.choice.violation));
    if (better) e.result = r, e.choice = c, e.gains = g, e.objective = obj;
  }
  e.violation = e.choice.violation;
  e.blocking = e.choice.blocking;
  if (e.choice.feasible && simulate && o_.simulate) {
    check_torque(e, active_);
    if (o_.objective == SynthObjective::Torque) e.objective = e.torque_peak;
  } else if (o_.objective == SynthObjective::Torque) {
    e.objective = 1e4 * (1 + std::max(0.0, e.violation));  // infeasible: COBYLA's constraint leads
  }
  return e;
}

void Searcher::check_torque(Evaluation& e, const std::vector<int>& which) {
  const ControllerKind controller = result_info(*e.result).controller;
  std::vector<PlantPoint> points;
  for (int i : which) points.push_back(corners_[i]);
  e.torque_checked = true;
  e.torque_peak = 0;
  double worst = 0;
  for (double tb : tbeta_) {
    const std::vector<CornerRun> runs = simulate_corners(run_, e.gains, controller, tb, points, o_.threads);
    for (size_t k = 0; k < runs.size(); ++k) {
      const CornerRun& run = runs[k];
      double ratio = run.diverged ? 1e3 : 0;
      const std::vector<double>& peak = run.metrics.tau_max_per_joint;
      for (size_t i = 0; i < peak.size(); ++i) {
        ratio = std::max(ratio, peak[i] / spec_.robot.torque_limit[i]);
        e.torque_peak = std::max(e.torque_peak, peak[i]);
      }
      if (ratio > worst) {
        worst = ratio;
        std::ostringstream o;
        o.precision(4);
        if (run.diverged) o << "the simulation diverged at corner " << run.corner << ", " << run.point.payload << " kg: " << run.note;
        else o << "torque limits: a peak torque reaches " << ratio << " x its limit at corner " << run.corner << ", "
               << run.point.payload << " kg, T_beta = " << format_duration(tb);
        e.torque_note = o.str();
      }
      corner_ratio_[which[k]] = std::max(corner_ratio_[which[k]], ratio);
    }
  }
  e.torque_ratio = worst;
  if (worst > 1.0) {
    const double v = std::min(std::log(worst), 50.0);
    if (v > e.violation) e.violation = v, e.blocking = e.torque_note;
  }
}

bool Searcher::better(const Evaluation& a, const Evaluation& b) {
  if (a.feasible() != b.feasible()) return a.feasible();
  return a.feasible() ? a.objective < b.objective : a.violation < b.violation;
}

Evaluation Searcher::evaluate(const std::vector<double>& u, const std::string& stage) {
  const Outer x = decode(u);
  const ProposedGains g = gains_at(x);
  const std::vector<RawBounds>* found = nullptr;
  try {
    found = &bounds_for(g, o_.search_budget);
  } catch (const NumericalError& err) {  // e.g. the lemma's g(kappa) search: the candidate is out
    Evaluation e;
    e.x = x, e.gains = g, e.violation = 50, e.objective = 1e30;
    e.blocking = std::string("numerical failure for these gains: ") + err.what();
    ++candidates_;
    if (!best_) best_ = e;
    if (o_.progress) o_.progress("synth [" + stage + "] " + e.blocking);
    return e;
  }
  const std::vector<RawBounds>& raw = *found;
  if (active_.empty() && o_.simulate) {  // the first feasible candidate picks the active corners
    Evaluation probe = assess(x, raw, false);
    if (probe.choice.feasible) choose_active_corners(probe);
  }
  Evaluation e = assess(x, raw, true);
  ++candidates_;
  if (!best_ || better(e, *best_)) best_ = e;
  if (o_.progress) o_.progress(progress_line(stage, e));
  return e;
}

void Searcher::choose_active_corners(Evaluation& probe) {
  std::vector<int> all(corners_.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  corner_ratio_.assign(corners_.size(), 0.0);
  check_torque(probe, all);
  std::vector<int> order = all;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return corner_ratio_[a] > corner_ratio_[b]; });
  order.resize(std::min<size_t>(order.size(), std::max(1, o_.active_corners)));
  active_ = order;
}

void Searcher::search(const std::vector<double>& start, bool with_design) {
  const int dims = this->dims();
  std::vector<double> best_u = start;
  if (dims == 0) {
    evaluate(start, "fixed");
    return;
  }
  if (with_design) {
    const int points = o_.grid_points > 0 ? o_.grid_points : 32 * dims + 32;
    evaluate(start, "design 1/" + std::to_string(points));
    for (int k = 1; k < points; ++k) evaluate(halton(k, dims), "design " + std::to_string(k + 1) + "/" + std::to_string(points));
    best_u = encode(best_->x);
    if (stretch_ && !per_joint_) best_u.back() = best_->x.stretch;
  }
  nlopt::opt opt(nlopt::LN_COBYLA, dims);
  opt.set_lower_bounds(std::vector<double>(dims, 0.0));
  opt.set_upper_bounds(std::vector<double>(dims, 1.0));
  opt.set_initial_step(0.08);
  opt.set_xtol_abs(1e-7);
  opt.set_ftol_rel(1e-10);
  const int local = o_.local_evaluations > 0 ? o_.local_evaluations : 15 * dims + 10;
  opt.set_maxeval(local);
  struct Ctx { Searcher* s; int k; int total; Evaluation last; };
  Ctx ctx{this, 0, local, {}};
  opt.set_min_objective(
      [](unsigned, const double* u, double*, void* data) {
        Ctx& c = *static_cast<Ctx*>(data);
        const std::vector<double> v(u, u + c.s->dims());
        c.last = c.s->evaluate(v, "cobyla " + std::to_string(++c.k) + "/" + std::to_string(c.total));
        return std::log(std::max(c.last.objective, 1e-300));
      },
      &ctx);
  opt.add_inequality_constraint(
      [](unsigned, const double* u, double*, void* data) {
        Ctx& c = *static_cast<Ctx*>(data);
        const std::vector<double> v(u, u + c.s->dims());
        if (c.s->encode_matches(c.last, v)) return c.last.violation;
        return c.s->evaluate(v, "cobyla constraint").violation;
      },
      &ctx, 1e-9);
  double f = 0;
  try {
    opt.optimize(best_u, f);
  } catch (const nlopt::roundoff_limited&) {
  } catch (const std::runtime_error& err) {
    if (o_.progress) o_.progress(std::string("synth: COBYLA stopped: ") + err.what());
  }
}

int Searcher::dims() const {
  if (per_joint_)
    return joint_dims_ * (int(o_.vary[static_cast<int>(Gain::Kv)]) + int(o_.vary[static_cast<int>(Gain::Kp)]));
  return static_cast<int>(outer_.size()) + (stretch_ ? 1 : 0);
}

bool Searcher::encode_matches(const Evaluation& e, const std::vector<double>& u) const {
  if (!e.result) return false;
  const Outer x = decode(u);
  auto same = [](const VecN& a, const VecN& b) { return a.size() == b.size() && (a.size() == 0 || a == b); };
  return x.kv == e.x.kv && x.kp == e.x.kp && x.ks == e.x.ks && x.gamma == e.x.gamma && x.stretch == e.x.stretch &&
         same(x.kv_scale, e.x.kv_scale) && same(x.kp_scale, e.x.kp_scale);
}

}  // namespace synth
}  // namespace cdcsynth
