#include "cdcsynth/dynamics/evaluate.hpp"

#include "cdcsynth/dynamics/algorithms.hpp"

namespace cdcsynth {

DynamicsTerms evaluate_dynamics(const RobotDescription& robot, const VecN& q, const VecN& qd,
                                const VecN& qdd) {
  const Model model = build_model(robot);
  Data data(model.n);
  DynamicsTerms out;
  out.D = mass_matrix(model, data, q);
  out.h = bias_torque(model, data, q, qd);
  out.gravity = gravity_torque(model, data, q);
  out.tau = rnea(model, data, q, qd, qdd);
  out.ddq_check = forward_dynamics(model, data, q, qd, out.tau);
  return out;
}

}  // namespace cdcsynth
