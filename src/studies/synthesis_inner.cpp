// The inner, closed-form part of the synthesis: for fixed (K_v, K_p, k_s, gamma) the bounds
// N, M are fixed numbers, and every condition on (Delta, k_o) is linear in (gamma + Delta)
// and Delta (docs/synthesis.md, section 2):
//   Corollary 1 (48) / 2 (69):  k_o > N (1 + Delta/gamma) / (1 - M) = b (gamma + Delta),
//                               b = N / (gamma (1 - M)), needs M < 1;
//   Theorem 1 (39) / 2 (60):    b (gamma + Delta) < k_o < u (gamma + Delta),
//                               b = N / gamma, u = (k_s - rho) / M;
//   sampled-data margin:        (k_s + k_o/Delta) T_alpha <= m  <=>  k_o <= K Delta,
//                               K = m / T_alpha - k_s.
// With k_o = F b (gamma + Delta) (F > 1: strictly above the lower side) the margin reads
// Delta >= F b gamma / (K - F b): feasible iff F b < K, whatever gamma is.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cdcsynth/studies/synthesis.hpp"
#include "cdcsynth/io/output.hpp"

namespace cdcsynth {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kViolationCap = 50.0;  // log-ratio reported for "impossible" (keeps NLopt finite)

std::string num(double v) { return format_number(v, 4); }

// Records a constraint ratio (> 1: violated); keeps the worst one as the blocking reason.
struct WorstConstraint {
  double violation = -kInf;
  std::string blocking;
  void offer(double ratio, const std::string& why) {
    const double v = std::isfinite(ratio) ? std::min(std::log(std::max(ratio, 1e-300)), kViolationCap)
                                          : kViolationCap;
    if (v > violation) {
      violation = v;
      blocking = ratio > 1.0 ? why : "";
    }
  }
};

}  // namespace

InnerChoice choose_delta_ko(const InnerProblem& p, const ResultBounds& bounds) {
  InnerChoice out;
  WorstConstraint worst;
  const double F = p.ko_factor, g = p.gamma;
  // Lower coefficient b and upper coefficient u over every T_beta.
  double b = 0, u = kInf, m_max = 0;
  for (size_t j = 0; j < bounds.N.size(); ++j) {
    const double N = bounds.N[j], M = bounds.M[j];
    m_max = std::max(m_max, M);
    if (p.theorem) {
      b = std::max(b, N / g);
      if (M > 0) u = std::min(u, (p.ks - p.rho) / M);
    } else {
      b = std::max(b, M < 1.0 ? N / (g * (1.0 - M)) : kInf);
    }
  }
  // M -> 1 from below sends b, hence the margin's ratio, to infinity: M >= 1 is as far
  // from feasible as anything (the cap), which keeps the constraint continuous for COBYLA.
  if (!p.theorem) worst.offer(m_max >= 1.0 ? kInf : m_max, "the corollary needs M < 1, M = " + num(m_max));
  if (p.theorem) {
    worst.offer(p.ks > p.rho ? F * b / u : kInf,
                p.ks > p.rho ? "the theorem's interval is empty: " + num(F) + " x N(1+Delta/gamma) >= (k_s-rho)(Delta+gamma)/M, ratio " + num(F * b / u)
                             : "the theorem needs k_s > rho");
  }
  const double c = F * b;  // k_o = c (gamma + Delta) is the choice when k_o is free
  const double K = p.margin / p.talpha - p.ks;
  const auto margin_of = [&](double ko, double delta) {
    return delta > 0 ? (p.ks + ko / delta) * p.talpha : (ko > 0 ? kInf : p.ks * p.talpha);
  };
  const std::string margin_text = "sampled-data margin (k_s + k_o/Delta) T_alpha <= " + num(p.margin);

  double delta = 0, ko = 0;
  if (!p.fixed_ko) {
    if (p.fixed_delta) {
      delta = *p.fixed_delta;
    } else {
      const double dmin = K > c ? c * g / (K - c) : kInf;  // margin: Delta >= c gamma / (K - c)
      const double lo = std::max(p.delta_range.lo, dmin);
      if (lo > p.delta_range.hi || !std::isfinite(lo)) {
        delta = p.delta_range.hi;  // the least margin in range
      } else if (p.smallest_delta) {
        delta = lo;
      } else {
        const double t = std::clamp(p.delta_stretch, 0.0, 1.0);
        delta = lo * std::pow(p.delta_range.hi / lo, t);
      }
    }
    ko = std::isfinite(c) ? c * (g + delta) : kInf;
    const double d_far = p.fixed_delta ? delta : p.delta_range.hi;  // the least margin is at the widest layer
    out.margin_needed = std::isfinite(c) ? margin_of(c * (g + d_far), d_far) : kInf;
  } else {
    // k_o given: the lower side bounds Delta above, the margin (and a theorem's upper
    // side) below; take the smallest admissible Delta (or stretch towards the largest).
    ko = *p.fixed_ko;
    const double lo_range = p.fixed_delta ? *p.fixed_delta : p.delta_range.lo;
    const double hi_range = p.fixed_delta ? *p.fixed_delta : p.delta_range.hi;
    const double hi = std::min(hi_range, c > 0 ? ko / c - g : kInf);
    double lo = std::max(lo_range, K > 0 ? ko / K : kInf);
    if (p.theorem && std::isfinite(u)) lo = std::max(lo, (ko / u - g) * (1 + 1e-12));
    if (lo <= hi && p.smallest_delta) delta = lo;
    else if (lo <= hi) delta = lo * std::pow(hi / lo, std::clamp(p.delta_stretch, 0.0, 1.0));
    else delta = std::clamp(std::isfinite(lo) ? lo : hi_range, lo_range, hi_range);
    out.margin_needed = margin_of(ko, std::max(delta, std::max(hi, lo_range)));
    worst.offer(c * (g + delta) / ko, "k_o = " + num(ko) + " rad/s^2 is not above " + num(F) +
                                          " x its lower side " + num(b * (g + delta)) + " rad/s^2");
    if (p.theorem && std::isfinite(u))
      worst.offer(ko / (u * (g + delta)), "k_o = " + num(ko) + " rad/s^2 is not below the upper side " +
                                              num(u * (g + delta)) + " rad/s^2");
  }
  if (!std::isfinite(b)) {
    // A corollary with M >= 1: no k_o exists, the margin has nothing to say.
  } else if (K <= 0) {
    worst.offer(p.ks * p.talpha / p.margin, margin_text + " fails already for k_o = 0: k_s T_alpha = " + num(p.ks * p.talpha));
  } else {
    const double needed = out.margin_needed;
    worst.offer(margin_of(ko, delta) / p.margin, margin_text + " fails: the least value reachable is " +
                                                    num(needed) + " (" + num(needed / p.margin) + " x the limit)");
  }
  out.delta = delta;
  out.ko = ko;
  out.ko_lower = b * (g + delta);
  if (p.theorem && std::isfinite(u)) out.ko_upper = u * (g + delta);
  out.margin_value = margin_of(ko, delta);
  out.violation = worst.violation;
  out.blocking = worst.blocking;
  out.feasible = out.violation <= 1e-12 && std::isfinite(ko);
  return out;
}

GuaranteedBound guaranteed_bound(const Neighbourhood& nb) {
  GuaranteedBound g;
  if (nb.infinity_norm) {  // the box: ||x - x_d||_2 <= sqrt(sum of the squared half-widths)
    g.state = std::sqrt(nb.box_e.squaredNorm() + nb.box_edot.squaredNorm());
    g.position = nb.box_e.norm();
  } else if (nb.joint_ball) {
    g.state = g.position = nb.radius_state;
  } else {
    g.state = std::hypot(nb.radius_e, nb.radius_edot);
    g.position = nb.radius_e;
  }
  return g;
}

}  // namespace cdcsynth
