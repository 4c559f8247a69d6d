// Instantiates the templated algorithms for double and builds the engine model.
#include "cdcsynth/dynamics/algorithms.hxx"

#include <Eigen/Cholesky>

#include "cdcsynth/model/errors.hpp"

namespace cdcsynth {

template const VecNT<double>& rnea(const Model&, Data&, const VecNT<double>&,
                                   const VecNT<double>&, const VecNT<double>&);
template const VecNT<double>& bias_torque(const Model&, Data&, const VecNT<double>&,
                                          const VecNT<double>&);
template const VecNT<double>& gravity_torque(const Model&, Data&, const VecNT<double>&);
template const MatNT<double>& mass_matrix(const Model&, Data&, const VecNT<double>&);
template void forward_kinematics(const Model&, Data&, const VecNT<double>&);
template double potential_energy(const Model&, Data&, const VecNT<double>&);

Model build_model(const RobotDescription& robot) {
  Model m;
  m.n = robot.dof();
  if (m.n < 1 || m.n > kMaxDof)
    throw InputError("links", "a chain of 1 to " + std::to_string(kMaxDof) +
                                  " revolute joints is supported, got " + std::to_string(m.n));
  for (int i = 0; i < m.n; ++i) {
    const Body& b = robot.bodies[i];
    m.R_placement[i] = b.placement.R;
    m.p_placement[i] = b.placement.p;
    m.mass[i] = b.mass;
    m.com[i] = b.com;
    m.first_moment[i] = b.mass * b.com;
    // Parallel-axis theorem: inertia about the body origin.
    m.inertia_origin[i] =
        b.inertia + b.mass * (b.com.squaredNorm() * Mat3::Identity() - b.com * b.com.transpose());
  }
  m.gravity = robot.gravity;
  m.R_tool = robot.tool.R;
  m.p_tool = robot.tool.p;
  return m;
}

const VecN& forward_dynamics(const Model& model, Data& data, const VecN& q, const VecN& v,
                             const VecN& tau) {
  mass_matrix(model, data, q);
  bias_torque(model, data, q, v);
  data.ddq = tau - data.tau;
  Eigen::LLT<MatN> llt(data.D);
  if (llt.info() != Eigen::Success)
    throw NumericalError("forward dynamics: the mass matrix D(q) is not positive definite");
  llt.solveInPlace(data.ddq);
  return data.ddq;
}

double kinetic_energy(const Model& model, Data& data, const VecN& q, const VecN& v) {
  mass_matrix(model, data, q);
  return 0.5 * v.dot(data.D * v);
}

}  // namespace cdcsynth
