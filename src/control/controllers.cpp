// The controller factory, the tick arithmetic and the sampled sliding vector (74)-(75).
#include "cdcsynth/control/controllers.hpp"

#include <cmath>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {

SlidingSurface::SlidingSurface(const VecN& kv, const VecN& kp, double talpha)
    : kv_(kv), kp_tilde_(talpha * kp), integral_(VecN::Zero(kv.size())), s_(VecN::Zero(kv.size())) {}

void SlidingSurface::reset() {
  integral_.setZero();
  s_.setZero();
}

const VecN& SlidingSurface::update(long k, const VecN& e, const VecN& edot) {
  if (k == 0)
    integral_.setZero();                              // int(0) = 0
  else
    integral_ += kp_tilde_.cwiseProduct(e);           // (74), K~_p = T_alpha K_p
  s_ = edot + kv_.cwiseProduct(e) + integral_;        // (75)
  return s_;
}

const VecN& run_tick(DiscreteController& controller, long k, const Measurement& y,
                     const TrajectoryPoint& desired) {
  const ControllerTiming& t = controller.timing();
  if (t.feedforward && k % t.feedforward->ticks == 0) controller.latch_feedforward(k / t.feedforward->ticks);
  if (t.computation && t.computation->ticks > 0 && k % t.computation->ticks == 0) controller.start_computation(k, y);
  return controller.feedback(k, y, desired);
}



std::unique_ptr<DiscreteController> make_controller(const std::string& name, const RunInputs& run,
                                                    const ProposedGains& gains,
                                                    const Trajectory& trajectory,
                                                    std::optional<double> tbeta,
                                                    bool interpolate_feedforward) {
  const ControllerInfo& info = controller_info(name);
  const Model model = build_model(*run.robot);
  const double talpha = run.sampling.talpha;
  if (info.ctm) {
    const CtmTiming timing =
        (info.kind == ControllerKind::CtmDelay || run.ctm.timing == "delay") ? CtmTiming::Delay : CtmTiming::Paper;
    return make_computed_torque(model, run.ctm, timing, talpha, trajectory, name);
  }
  ProposedOptions o;
  o.saturation = info.infinity_norm ? Saturation::PerJoint : Saturation::VectorNorm;  // (53) : (32)
  o.placement = info.combined ? ModelPlacement::Measured : ModelPlacement::SampledDesired;
  if (!tbeta) throw InputError("--tbeta", name + " needs a feedforward period T_beta");
  o.talpha = talpha;
  o.tbeta = *tbeta;
  o.interpolate_feedforward = interpolate_feedforward;
  return make_proposed(model, gains, o, trajectory, name);
}

}  // namespace cdcsynth
