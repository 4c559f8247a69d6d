// synth --per-joint-gains (docs/synthesis.md, "Per-joint gains"): after the scalar search,
// per-joint scales of K_v and K_p about the best scalar set, log-mapped from the unit cube
// onto [1/4, 4] (u = 1/2 is a scale of 1, the scalar set itself).
#include <algorithm>
#include <cmath>

#include "synthesis_search.hpp"

namespace cdcsynth::synth {
namespace {

constexpr double kScaleSpan = 4.0;
double scale_of(double u) { return std::pow(kScaleSpan, 2 * std::clamp(u, 0.0, 1.0) - 1); }
double unit_of(double scale) { return std::clamp(0.5 + 0.5 * std::log(scale) / std::log(kScaleSpan), 0.0, 1.0); }

}  // namespace

void Searcher::per_joint_about(const Outer& base) {
  const int n = spec_.dof();
  per_joint_ = true;
  base_ = base;
  if (base_.kv_scale.size() != n) base_.kv_scale = VecN::Ones(n);
  if (base_.kp_scale.size() != n) base_.kp_scale = VecN::Ones(n);
  joint_dims_ = n;
}

Outer Searcher::decode_per_joint(const std::vector<double>& u) const {
  Outer x = base_;
  size_t d = 0;
  for (Gain g : {Gain::Kv, Gain::Kp}) {
    if (!o_.vary[static_cast<int>(g)]) continue;
    VecN& sc = g == Gain::Kv ? x.kv_scale : x.kp_scale;
    // 4 significant digits: the reported gains stay readable and the bounds' cache can hit.
    for (int i = 0; i < joint_dims_; ++i) sc[i] = round_sig(scale_of(u[d++]), 4, 0);
  }
  return x;
}

std::vector<double> Searcher::encode_per_joint(const Outer& x) const {
  std::vector<double> u;
  for (Gain g : {Gain::Kv, Gain::Kp}) {
    if (!o_.vary[static_cast<int>(g)]) continue;
    const VecN& sc = g == Gain::Kv ? x.kv_scale : x.kp_scale;
    for (int i = 0; i < joint_dims_; ++i) u.push_back(sc.size() == joint_dims_ ? unit_of(sc[i]) : 0.5);
  }
  return u;
}

void Searcher::apply_scales(ProposedGains& g, const Outer& x) const {
  const int n = spec_.dof();
  auto scaled = [&](VecN& k, const VecN& scale, Gain which) {
    if (scale.size() != n || !o_.vary[static_cast<int>(which)]) return;
    const GainRange& r = o_.range[static_cast<int>(which)];  // inside --range, like the scalar value
    for (int i = 0; i < n; ++i) k[i] = std::clamp(k[i] * scale[i], r.lo, r.hi);
  };
  scaled(g.kv, x.kv_scale, Gain::Kv);
  scaled(g.kp, x.kp_scale, Gain::Kp);
}

}  // namespace cdcsynth::synth
