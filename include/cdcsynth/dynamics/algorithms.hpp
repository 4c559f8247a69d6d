#pragma once
// Rigid-body algorithms over (model, data, q, v, a), as free functions templated on the
// scalar (Pinocchio's pattern): the recursive Newton-Euler of Luh, Walker and Paul and the
// composite-rigid-body mass matrix, in 3-vector form (algorithms.hxx says which). Every
// joint vector argument (q [rad], v [rad/s], a [rad/s^2], tau [N m]) has model.n entries:
// each entry point checks it and throws std::invalid_argument otherwise. Each algorithm
// writes its own field of `data` (tau, nle, g, D, ddq) and returns a reference to it, valid
// until the next call of the same algorithm on that data.
// Definitions live in algorithms.hxx, instantiated for double in src/dynamics/algorithms.cpp
// (and for intervals in interval_algorithms.cpp); include the .hxx only to instantiate
// another scalar.
#include "cdcsynth/dynamics/model.hpp"

namespace cdcsynth {

/// Recursive Newton-Euler: tau = D(q) a + h(q, v), gravity included. \return data.tau
/// (model.n, N m). With a drive train, D includes the armature and h the joint friction
/// (model.hpp).
template <class S>
const VecNT<S>& rnea(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q,
                     const VecNT<S>& v, const VecNT<S>& a);

/// h(q, v): Coriolis, centrifugal and gravity torques, and friction (RNEA with a = 0).
/// \return data.nle (model.n, N m).
template <class S>
const VecNT<S>& bias_torque(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q,
                            const VecNT<S>& v);

/// Gravity torques g(q) (RNEA with v = a = 0). \return data.g (model.n, N m).
template <class S>
const VecNT<S>& gravity_torque(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q);

/// Composite-rigid-body algorithm: the joint-space inertia D(q), full symmetric.
/// \return data.D (model.n x model.n, kg m^2).
template <class S>
const MatNT<S>& mass_matrix(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q);

/// Body poses in the base frame, in data.R_world / data.p_world (model.n each).
template <class S>
void forward_kinematics(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q);

/// Potential energy -sum m_i g . c_i (J), zero at the base origin.
template <class S>
S potential_energy(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q);

extern template const VecNT<double>& rnea(const Model&, Data&, const VecNT<double>&,
                                          const VecNT<double>&, const VecNT<double>&);
extern template const VecNT<double>& bias_torque(const Model&, Data&, const VecNT<double>&,
                                                 const VecNT<double>&);
extern template const VecNT<double>& gravity_torque(const Model&, Data&, const VecNT<double>&);
extern template const MatNT<double>& mass_matrix(const Model&, Data&, const VecNT<double>&);
extern template void forward_kinematics(const Model&, Data&, const VecNT<double>&);
extern template double potential_energy(const Model&, Data&, const VecNT<double>&);

/// Forward dynamics q'' = D^-1 (tau - h) by Cholesky (double only). \return data.ddq
/// (model.n, rad/s^2); also sets data.nle, data.D and data.L. Throws NumericalError when D
/// is not numerically positive definite.
const VecN& forward_dynamics(const Model& model, Data& data, const VecN& q, const VecN& v,
                             const VecN& tau);

/// Kinetic energy 1/2 v' D v (J).
double kinetic_energy(const Model& model, Data& data, const VecN& q, const VecN& v);

}  // namespace cdcsynth
