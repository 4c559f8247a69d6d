// Instantiates the templated algorithms for double and builds the engine model.
#include "cdcsynth/dynamics/algorithms.hxx"

#include <Eigen/Cholesky>
#include <cmath>

#include "cdcsynth/io/errors.hpp"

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
  m.drive_train = robot.has_drive_train();
  for (int i = 0; i < m.n; ++i) {
    m.armature[i] = robot.bodies[i].armature;
    m.viscous[i] = robot.bodies[i].viscous;
    m.coulomb[i] = robot.bodies[i].coulomb;
  }
  m.coulomb_velocity = robot.coulomb_velocity;
  m.gravity = robot.gravity;
  return m;
}

const VecN& forward_dynamics(const Model& model, Data& data, const VecN& q, const VecN& v,
                             const VecN& tau) {
  detail::check_size("forward_dynamics", "q", q, model.n);
  detail::check_size("forward_dynamics", "v", v, model.n);
  detail::check_size("forward_dynamics", "tau", tau, model.n);
  // One set of joint rotations serves both the bias (RNEA with a = 0) and D (CRBA).
  detail::update_rotations(model, data, q);
  detail::rnea_passes(model, data, &v, static_cast<const VecN*>(nullptr), data.nle);
  detail::crba_passes(model, data);
  data.ddq = tau - data.nle;
  // Eigen's LLT, factorising in place into data.L (no allocation): the one Cholesky of the
  // library (the disturbance evaluator uses the same).
  data.L = data.D;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(data.L);
  if (llt.info() != Eigen::Success)
    throw NumericalError("forward dynamics: the mass matrix D(q) is not positive definite");
  llt.solveInPlace(data.ddq);
  return data.ddq;
}

double kinetic_energy(const Model& model, Data& data, const VecN& q, const VecN& v) {
  detail::check_size("kinetic_energy", "v", v, model.n);
  mass_matrix(model, data, q);
  return 0.5 * v.dot(data.D * v);
}

}  // namespace cdcsynth
