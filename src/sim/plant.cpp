#include "cdcsynth/sim/plant.hpp"

#include "cdcsynth/dynamics/algorithms.hpp"

namespace cdcsynth {

RigidBodyPlant::RigidBodyPlant(const RobotDescription& true_robot, PlantEngine engine)
    : model_(build_model(true_robot)), data_(true_robot.dof()),
      kernel_(engine == PlantEngine::kernel ? std::make_unique<ForwardKernel>(model_) : nullptr),
      q_(VecN::Zero(true_robot.dof())), qd_(VecN::Zero(true_robot.dof())) {}

void RigidBodyPlant::set_state(const VecN& q, const VecN& qd) {
  q_ = q;
  qd_ = qd;
}

// (3): q'' = D^-1 (tau - h).
const VecN& RigidBodyPlant::acceleration(const VecN& q, const VecN& qd, const VecN& tau) {
  return forward_dynamics(model_, data_, q, qd, tau);
}

void RigidBodyPlant::advance(const VecN& tau, double duration, int steps) {
  const double h = duration / steps;
  if (kernel_) {
    kernel_->rk4(q_.data(), qd_.data(), tau.data(), h, steps);
    return;
  }
  for (int i = 0; i < steps; ++i) {
    // Classical RK4 on (q, q'): k = (dq, dq').
    const VecN k1q = qd_;
    const VecN k1v = acceleration(q_, qd_, tau);
    const VecN q2 = q_ + 0.5 * h * k1q, v2 = qd_ + 0.5 * h * k1v;
    const VecN k2v = acceleration(q2, v2, tau);
    const VecN q3 = q_ + 0.5 * h * v2, v3 = qd_ + 0.5 * h * k2v;
    const VecN k3v = acceleration(q3, v3, tau);
    const VecN q4 = q_ + h * v3, v4 = qd_ + h * k3v;
    const VecN k4v = acceleration(q4, v4, tau);
    q_ += (h / 6.0) * (k1q + 2.0 * v2 + 2.0 * v3 + v4);
    qd_ += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
}

}  // namespace cdcsynth
