// The computed-torque method (Figure 2): tau = D^(q)(q''_d - K_v e' - K_p e) + h^(q, q'),
// one inverse-dynamics call of the controller's model (28), whose computation takes T_gamma.
//
// Paper timing: the computer starts a model evaluation at every multiple j T_gamma with
// the measurement and the desired trajectory of that instant, and the result is applied on
// [(j+1) T_gamma, (j+2) T_gamma). So the torque on [j, j+1) T_gamma comes from the data at
// (j-1) T_gamma; the first interval (j = 0), which has no earlier data, uses t = 0.
// Delay timing: the torque changes at every tick k, computed from the measurement (and the
// desired trajectory) T_gamma earlier, the data at t = 0 until T_gamma has elapsed.
#include <vector>

#include "cdcsynth/control/controllers.hpp"
#include "cdcsynth/dynamics/algorithms.hpp"

namespace cdcsynth {
namespace {

class ComputedTorque final : public DiscreteController {
 public:
  ComputedTorque(const Model& model, const CtmSpec& gains, CtmTiming timing, double talpha,
                 const Trajectory& trajectory, std::string name)
      : model_(model), data_(model.n), kp_(gains.kp), kv_(gains.kv), mode_(timing),
        trajectory_(trajectory), name_(std::move(name)) {
    timing_.feedback_period = talpha;
    // T_gamma = 0 (no computation delay, used by tests): the torque of tick k uses tick k.
    delay_ = gains.tgamma == 0 ? TickPeriod{0, 0.0} : tick_period(gains.tgamma, talpha, "ctm.tgamma");
    // Paper timing declares T_gamma as an event period; delay timing is a pure delay.
    if (mode_ == CtmTiming::Paper && delay_.ticks > 0) timing_.computation = delay_;
    history_.resize(delay_.ticks + 1);
    reset();
  }

  // Paper timing, the T_gamma event at tick k: apply what was computed from the data of the
  // previous multiple (or of t = 0 at the start), and start computing from y.
  void start_computation(long k, const Measurement& y) override {
    if (k == 0) held_k_ = 0, held_ = y;
    tau_ = torque(held_k_, held_);
    held_k_ = k;
    held_ = y;
  }

  const VecN& feedback(long k, const Measurement& y, const TrajectoryPoint& /*desired*/) override {
    const long g = delay_.ticks;
    if (g == 0) {
      tau_ = torque(k, y);
      return tau_;
    }
    if (mode_ == CtmTiming::Paper) return tau_;  // held between T_gamma events
    // Delay timing: a ring buffer of the last T_gamma / T_alpha + 1 measurements.
    history_[k % history_.size()] = y;
    const long source = k >= g ? k - g : 0;
    tau_ = torque(source, history_[source % history_.size()]);
    return tau_;
  }

  void reset() override {
    tau_ = VecN::Zero(model_.n);
    held_k_ = 0;
  }
  const ControllerTiming& timing() const override { return timing_; }
  const std::string& name() const override { return name_; }

 private:
  // (28) with q'' replaced by the outer loop's acceleration.
  const VecN& torque(long k, const Measurement& y) {
    const TrajectoryPoint d = trajectory_.at(k * timing_.feedback_period);
    const VecN a = d.qdd - kv_.cwiseProduct(y.qd - d.qd) - kp_.cwiseProduct(y.q - d.q);
    return rnea(model_, data_, y.q, y.qd, a);
  }

  Model model_;
  Data data_;
  VecN kp_, kv_;
  CtmTiming mode_;
  const Trajectory& trajectory_;
  std::string name_;
  ControllerTiming timing_;
  TickPeriod delay_;                  // T_gamma in ticks
  std::vector<Measurement> history_;  // sized once, never reallocated in the loop
  Measurement held_;
  long held_k_ = 0;
  VecN tau_;
};

}  // namespace

std::unique_ptr<DiscreteController> make_computed_torque(const Model& model, const CtmSpec& gains,
                                                         CtmTiming timing, double talpha,
                                                         const Trajectory& trajectory,
                                                         const std::string& name) {
  return std::make_unique<ComputedTorque>(model, gains, timing, talpha, trajectory, name);
}

}  // namespace cdcsynth
