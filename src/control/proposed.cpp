// The proposed composite controllers, Figure 3.
//
// Split form (29)-(31): tau = tau_ff + D^_d u_c, where tau_ff (30) and D^_d = D^(q-bar_d)
// (31) are evaluated at the desired trajectory sampled at k T_beta and held for T_beta
// (or, as an option, interpolated linearly between consecutive samples), and the feedback
// u_c of (32) or (53) is recomputed at every tick T_alpha from the measurement and the
// desired trajectory at that tick.
// Combined form (46)-(47), (67)-(68) with the notes.md erratum: tau = D^(q) u + h^(q, q'),
// u = q''-bar_d - K_v e' - K_p e - k_s s - k_o sat(s), the model evaluated at the measured
// state at every tick; only q''_d is the sampled (held or interpolated) one, since (46)
// substitutes the measurement for q-bar_d and q'-bar_d only.
#include <cmath>

#include "cdcsynth/control/controllers.hpp"
#include "cdcsynth/dynamics/algorithms.hpp"

namespace cdcsynth {
namespace {

// The terms that change only at multiples of T_beta.
struct FeedforwardSample {
  VecN tau_ff;  // (30), N m
  MatN D_d;     // (31), kg m^2
  VecN qdd_d;   // q''_d(j T_beta), rad/s^2
};

class Proposed final : public DiscreteController {
 public:
  Proposed(const Model& model, const ProposedGains& gains, const ProposedOptions& o,
           const Trajectory& trajectory, std::string name)
      : model_(model), data_(model.n), gains_(gains), options_(o), trajectory_(trajectory),
        name_(std::move(name)), surface_(gains.kv, gains.kp, o.talpha) {
    timing_.feedback_period = o.talpha;
    timing_.feedforward = tick_period(o.tbeta, o.talpha, "--tbeta");  // the spec's were checked at load
    reset();
  }

  void latch_feedforward(long j) override {  // the T_beta event j: resample (30)-(31)
    if (j == 0 || !options_.interpolate_feedforward)
      sample(j, current_);
    else
      current_ = next_;
    if (options_.interpolate_feedforward) sample(j + 1, next_);
    latched_ = j;
  }

  const VecN& feedback(long k, const Measurement& y, const TrajectoryPoint& d) override {
    const long b = timing_.feedforward->ticks;
    const double w = options_.interpolate_feedforward ? double(k - latched_ * b) / double(b) : 0.0;
    const VecN e = y.q - d.q, edot = y.qd - d.qd;
    const VecN& s = surface_.update(k, e, edot);  // (74)-(75)
    const VecN u_c = -gains_.kv.cwiseProduct(edot) - gains_.kp.cwiseProduct(e) -
                     gains_.ks * s - gains_.ko * saturation(s);  // (32) / (53)
    if (options_.placement == ModelPlacement::SampledDesired) {
      if (w == 0.0) {
        tau_ = current_.tau_ff + current_.D_d.lazyProduct(u_c);  // (29)-(31), no gemv call
      } else {
        const VecN tau_ff = (1 - w) * current_.tau_ff + w * next_.tau_ff;
        const MatN D_d = (1 - w) * current_.D_d + w * next_.D_d;
        tau_ = tau_ff + D_d * u_c;
      }
    } else {
      const VecN qdd_d = w == 0.0 ? current_.qdd_d : VecN((1 - w) * current_.qdd_d + w * next_.qdd_d);
      tau_ = rnea(model_, data_, y.q, y.qd, VecN(qdd_d + u_c));  // (46) / (67)
    }
    return tau_;
  }

  void reset() override {
    surface_.reset();
    tau_ = VecN::Zero(model_.n);
  }
  const ControllerTiming& timing() const override { return timing_; }
  const std::string& name() const override { return name_; }

 private:
  void sample(long j, FeedforwardSample& out) {
    const TrajectoryPoint d = trajectory_.at(j * timing_.feedforward->seconds);
    out.qdd_d = d.qdd;
    if (options_.placement == ModelPlacement::Measured) return;
    out.tau_ff = rnea(model_, data_, d.q, d.qd, d.qdd);  // (30): D^(q-bar) q''-bar + h^(q-bar, q'-bar)
    out.D_d = mass_matrix(model_, data_, d.q);           // (31)
  }

  VecN saturation(const VecN& s) const {
    if (options_.saturation == Saturation::VectorNorm) {  // (32)
      const double den = s.norm() + gains_.delta;
      return den > 0 ? VecN(s / den) : VecN(VecN::Zero(s.size()));
    }
    VecN sigma(s.size());  // (54)
    for (int i = 0; i < s.size(); ++i) {
      const double den = std::fabs(s[i]) + gains_.delta;
      sigma[i] = den > 0 ? s[i] / den : 0.0;
    }
    return sigma;
  }

  Model model_;
  Data data_;
  ProposedGains gains_;
  ProposedOptions options_;
  const Trajectory& trajectory_;
  std::string name_;
  ControllerTiming timing_;
  SlidingSurface surface_;
  FeedforwardSample current_, next_;
  long latched_ = 0;  // the last T_beta event
  VecN tau_;
};

}  // namespace

std::unique_ptr<DiscreteController> make_proposed(const Model& model, const ProposedGains& gains,
                                                  const ProposedOptions& options,
                                                  const Trajectory& trajectory,
                                                  const std::string& name) {
  return std::make_unique<Proposed>(model, gains, options, trajectory, name);
}

}  // namespace cdcsynth
