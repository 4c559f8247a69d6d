#include "cdcsynth/studies/validation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/parallel.hpp"

namespace cdcsynth {
namespace {

// Per run: the worst ratios at the ticks, for every lemma variant at once.
class ClaimObserver final : public SampleObserver {
 public:
  ClaimObserver(const std::vector<Neighbourhood>& at_gamma, const std::vector<Neighbourhood>& unit,
                double gamma, bool inf)
      : at_gamma_(at_gamma), unit_(unit), gamma_(gamma), inf_(inf),
        theorem_(at_gamma.size(), 0.0), lemma_(unit.size(), 0.0),
        theorem_t_(at_gamma.size(), 0.0), lemma_t_(unit.size(), 0.0) {}

  void on_sample(const SampleView& v) override {
    const double s = inf_ ? v.s.cwiseAbs().maxCoeff() : v.s.norm();
    if (s / gamma_ > s_ratio_) s_ratio_ = s / gamma_, s_t_ = v.t;
    sup_s_ = std::max(sup_s_, s);
    for (size_t i = 0; i < at_gamma_.size(); ++i) {
      const double r = at_gamma_[i].ratio(v.e, v.edot);
      if (r > theorem_[i]) theorem_[i] = r, theorem_t_[i] = v.t;
      if (sup_s_ > 0) {  // the bound is homogeneous of degree 1 in gamma
        const double l = unit_[i].ratio(v.e, v.edot) / sup_s_;
        if (l > lemma_[i]) lemma_[i] = l, lemma_t_[i] = v.t;
      }
    }
  }

  const std::vector<Neighbourhood>& at_gamma_;
  const std::vector<Neighbourhood>& unit_;
  double gamma_;
  bool inf_;
  double s_ratio_ = 0, s_t_ = 0, sup_s_ = 0;
  std::vector<double> theorem_, lemma_, theorem_t_, lemma_t_;
};

}  // namespace

void Worst::offer(double r, double time, const PlantPoint& p) {
  if (r > ratio || (std::isnan(r) && !diverged)) {
    ratio = r;
    t = time;
    point = p;
  }
}

std::vector<PlantPoint> validation_points(const UncertaintySet& set, const ValidationOptions& o,
                                          int* corners, bool* sampled) {
  std::mt19937_64 rng(o.seed);
  std::vector<PlantPoint> points;
  const int p = set.size();
  const std::vector<double> payloads =
      set.payload_max > set.payload_min ? std::vector<double>{set.payload_min, set.payload_max}
                                        : std::vector<double>{set.payload_min};
  const double count = std::ldexp(1.0, p) * payloads.size();
  *sampled = count > o.max_corners;
  auto corner_point = [&](unsigned long long bits, double payload) {
    PlantPoint pt;
    pt.payload = payload;
    for (int k = 0; k < p; ++k) pt.relative.push_back(((bits >> k) & 1 ? 1.0 : -1.0) * set.parameters[k].bound);
    return pt;
  };
  if (!*sampled) {
    for (double m : payloads)
      for (unsigned long long bits = 0; bits < (1ULL << p); ++bits) points.push_back(corner_point(bits, m));
  } else {
    std::uniform_int_distribution<int> coin(0, 1);
    for (int i = 0; i < o.max_corners; ++i) {
      unsigned long long bits = 0;
      for (int k = 0; k < p; ++k) bits |= static_cast<unsigned long long>(coin(rng)) << k;
      points.push_back(corner_point(bits, payloads[coin(rng) % payloads.size()]));
    }
  }
  *corners = static_cast<int>(points.size());
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < o.samples; ++i) {
    PlantPoint pt;
    for (int k = 0; k < p; ++k) pt.relative.push_back(unit(rng) * set.parameters[k].bound);
    pt.payload = set.payload_min + 0.5 * (unit(rng) + 1.0) * (set.payload_max - set.payload_min);
    points.push_back(pt);
  }
  return points;
}

ValidationReport validate(const Spec& spec, const ValidationOptions& o) {
  ValidationReport report;
  report.gamma = spec.gains.gamma;
  report.lemma = compute_lemma(spec.gains.kv, spec.gains.kp, spec.analysis.kappa);
  const std::vector<PlantPoint> points =
      validation_points(spec.uncertainty, o, &report.corners, &report.corners_sampled);
  report.random_points = static_cast<int>(points.size()) - report.corners;

  std::vector<std::string> names;
  for (const std::string& n : o.controllers.empty() ? spec.controllers : o.controllers)
    if (!is_ctm(n)) names.push_back(n);
  if (names.empty()) names = default_controllers(true);
  const std::vector<double>& tbetas = o.tbetas.empty() ? spec.sampling.tbeta : o.tbetas;
  const std::vector<LemmaVariant> variants = default_variants();

  // Which claims are certified: the analysis' gain conditions at the spec's gains.
  std::optional<AnalysisResult> analysis;
  if (o.use_analysis) {
    AnalysisOptions ao;
    ao.tbeta = tbetas;
    ao.variants = variants;
    ao.budget = o.analysis_budget;
    ao.threads = o.threads;
    analysis = run_analysis(run_inputs(spec), ao);
    report.analysis_ran = true;
  }
  auto certified_by = [&](const std::string& controller, double tb, LemmaVariant variant) {
    // The analysis covers the controllers the results name (not their combined forms).
    const ControllerInfo& info = controller_info(controller);
    if (!analysis || info.ctm || info.combined) return std::string();
    for (const TbetaAnalysis& ta : analysis->runs) {
      if (std::fabs(ta.tbeta - tb) > 1e-12) continue;
      for (const VariantAnalysis& va : ta.variants) {
        if (va.variant != variant) continue;
        for (const GainCondition& c : va.conditions) {
          if (certifies(c.result, info) && c.certified()) return c.label;
        }
      }
    }
    return std::string();
  };

  const long total_runs = static_cast<long>(names.size() * tbetas.size() * points.size());
  std::atomic<long> runs_done{0};
  for (const std::string& name : names)
    for (double tb : tbetas) {
      ControllerCheck check;
      check.controller = name;
      check.tbeta_s = tb;
      check.infinity_norm = controller_info(name).infinity_norm;
      std::vector<Neighbourhood> at_gamma, unit;
      for (LemmaVariant v : variants) {
        at_gamma.push_back(neighbourhood(report.lemma, v, check.infinity_norm, report.gamma));
        unit.push_back(neighbourhood(report.lemma, v, check.infinity_norm, 1.0));
        check.variants.push_back({v, {}, {}, false, certified_by(name, tb, v), false});
      }
      // Runs are independent: spread them over the cores, then reduce in point order so
      // that the report does not depend on the thread count.
      struct PointResult {
        bool diverged = false;
        double s_ratio = 0, s_t = 0;
        std::vector<double> theorem, lemma, theorem_t, lemma_t;
      };
      std::vector<PointResult> results(points.size());
      parallel_for(points.size(), o.threads, [&](size_t i) {
          const PlantPoint& pt = points[i];
          SimulationCase c{name, pt.payload, tb, pt.relative, false};
          c.saturate = o.saturate;
          ClaimObserver obs(at_gamma, unit, report.gamma, check.infinity_norm);
          PointResult& r = results[i];
          try {
            simulate(run_inputs(spec), c, &obs);
          } catch (const NumericalError&) {
            r.diverged = true;
          }
          if (o.progress) o.progress(++runs_done, total_runs);
          r.s_ratio = obs.s_ratio_, r.s_t = obs.s_t_;
          r.theorem = obs.theorem_, r.lemma = obs.lemma_;
          r.theorem_t = obs.theorem_t_, r.lemma_t = obs.lemma_t_;
      });
      for (size_t i = 0; i < points.size(); ++i) {
        const PointResult& r = results[i];
        ++check.runs;
        if (r.diverged) {
          ++check.diverged;
          check.s.diverged = true;
          check.s.offer(INFINITY, r.s_t, points[i]);
          report.theorem_claim_violated = true;
        }
        check.s.offer(r.s_ratio, r.s_t, points[i]);
        for (size_t v = 0; v < variants.size(); ++v) {
          check.variants[v].theorem.offer(r.theorem[v], r.theorem_t[v], points[i]);
          check.variants[v].lemma.offer(r.lemma[v], r.lemma_t[v], points[i]);
        }
      }
      if (check.s.ratio > 1) report.theorem_claim_violated = true;
      for (VariantCheck& v : check.variants) {
        if (v.theorem.ratio > 1) report.theorem_claim_violated = true;
        v.lemma_violated = v.lemma.ratio > 1 + o.lemma_tolerance;
        report.lemma_implication_violated |= v.lemma_violated;
        v.certified_violated = !v.certified_by.empty() &&
                               (check.s.ratio > 1 || v.theorem.ratio > 1 || check.diverged > 0);
        report.certified_claim_violated |= v.certified_violated;
      }
      report.checks.push_back(std::move(check));
    }
  return report;
}

}  // namespace cdcsynth
