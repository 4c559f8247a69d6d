// The controller factory, the tick arithmetic and the sampled sliding vector (74)-(75).
#include "cdcsynth/control/controllers.hpp"

#include <cmath>

#include "cdcsynth/io/errors.hpp"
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

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> names{"ctm",      "ctm-delay",         "theorem1",
                                              "theorem2", "theorem1-combined", "theorem2-combined"};
  return names;
}

bool is_ctm(const std::string& name) { return name == "ctm" || name == "ctm-delay"; }

std::unique_ptr<DiscreteController> make_controller(const std::string& name, const Spec& spec,
                                                    const ProposedGains& gains,
                                                    const Trajectory& trajectory,
                                                    std::optional<double> tbeta,
                                                    bool interpolate_feedforward) {
  const Model model = build_model(spec.robot);
  const double talpha = spec.sampling.talpha;
  if (is_ctm(name)) {
    const CtmTiming timing =
        (name == "ctm-delay" || spec.ctm.timing == "delay") ? CtmTiming::Delay : CtmTiming::Paper;
    return make_computed_torque(model, spec.ctm, timing, talpha, trajectory, name);
  }
  ProposedOptions o;
  if (name == "theorem1" || name == "theorem1-combined")
    o.saturation = Saturation::VectorNorm;
  else if (name == "theorem2" || name == "theorem2-combined")
    o.saturation = Saturation::PerJoint;
  else
    throw InputError("--controller", "'" + name + "' is not a controller; use one of ctm, "
                                     "ctm-delay, theorem1, theorem2, theorem1-combined, "
                                     "theorem2-combined");
  o.placement = name.find("combined") != std::string::npos ? ModelPlacement::Measured
                                                             : ModelPlacement::SampledDesired;
  if (!tbeta) throw InputError("--tbeta", name + " needs a feedforward period T_beta");
  o.talpha = talpha;
  o.tbeta = *tbeta;
  o.interpolate_feedforward = interpolate_feedforward;
  return make_proposed(model, gains, o, trajectory, name);
}

}  // namespace cdcsynth
