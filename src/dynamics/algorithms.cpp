// Instantiates the templated algorithms for double and builds the engine model.
#include "cdcsynth/dynamics/algorithms.hxx"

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
  m.gravity = robot.gravity;
  m.R_tool = robot.tool.R;
  m.p_tool = robot.tool.p;
  return m;
}

namespace {

/// Solves A x = b in place (b becomes x) by Cholesky, A = L L^T, with L written to the lower
/// triangle of `L`. Plain loops: for n <= 8 they beat Eigen's blocked LLT on a dynamic-size
/// matrix. Returns false when A is not numerically positive definite.
bool cholesky_solve_in_place(const MatN& A, MatN& L, VecN& b) {
  const int n = static_cast<int>(A.rows());
  L.resize(n, n);
  for (int j = 0; j < n; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    L(j, j) = d;
    const double inv = 1.0 / d;
    for (int i = j + 1; i < n; ++i) {
      double x = A(i, j);
      for (int k = 0; k < j; ++k) x -= L(i, k) * L(j, k);
      L(i, j) = x * inv;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    double x = b[i];
    for (int k = 0; k < i; ++k) x -= L(i, k) * b[k];
    b[i] = x / L(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    double x = b[i];
    for (int k = i + 1; k < n; ++k) x -= L(k, i) * b[k];
    b[i] = x / L(i, i);
  }
  return true;
}

}  // namespace

const VecN& forward_dynamics(const Model& model, Data& data, const VecN& q, const VecN& v,
                             const VecN& tau) {
  // One set of joint rotations serves both the bias (RNEA with a = 0) and D (CRBA).
  detail::update_rotations(model, data, q);
  data.tau.resize(model.n);
  detail::rnea_passes(model, data, &v, static_cast<const VecN*>(nullptr), true);
  detail::crba_passes(model, data);
  data.ddq = tau - data.tau;
  if (!cholesky_solve_in_place(data.D, data.L, data.ddq))
    throw NumericalError("forward dynamics: the mass matrix D(q) is not positive definite");
  return data.ddq;
}

double kinetic_energy(const Model& model, Data& data, const VecN& q, const VecN& v) {
  mass_matrix(model, data, q);
  return 0.5 * v.dot(data.D * v);
}

}  // namespace cdcsynth
