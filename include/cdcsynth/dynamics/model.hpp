#pragma once
// Pinocchio-style split: ModelTpl is the constant description the algorithms read,
// DataTpl holds their scratch buffers. Both are templated on the scalar so that one
// Newton-Euler runs on double, intervals or autodiff; all storage is inline (std::array,
// fixed-maximum Eigen types), so no algorithm allocates.
#include <Eigen/Core>
#include <array>

#include "cdcsynth/model/robot.hpp"

namespace cdcsynth {

template <class S>
using Vec3T = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat3T = Eigen::Matrix<S, 3, 3>;
template <class S>
using VecNT = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
template <class S>
using MatNT = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;

template <class S>
struct ModelTpl {
  int n = 0;  // number of joints (= bodies); every joint vector the algorithms take has n entries
  // X_parent of each body: x_parent = R_placement (Rz(q) x) + p_placement.
  std::array<Mat3T<S>, kMaxDof> R_placement;
  std::array<Vec3T<S>, kMaxDof> p_placement;
  std::array<S, kMaxDof> mass;
  std::array<Vec3T<S>, kMaxDof> com;             // body frame
  std::array<Vec3T<S>, kMaxDof> first_moment;    // mass * com
  std::array<Mat3T<S>, kMaxDof> inertia_origin;  // about the body origin (on the joint axis)
  Vec3T<S> gravity;                              // base frame, m/s^2
  // Drive train (docs/spec.md): when `drive_train` is false all of it is zero and the
  // algorithms skip it. Joint i then needs, beyond the rigid bodies,
  //   armature_i q''_i + viscous_i q'_i + coulomb_i q'_i / sqrt(q'_i^2 + v_s^2):
  // the armature adds to D's diagonal, the friction to h(q, q').
  bool drive_train = false;
  std::array<S, kMaxDof> armature{}, viscous{}, coulomb{};  // kg m^2, N m s/rad, N m
  S coulomb_velocity = S(0.01);                             // v_s, rad/s

  template <class T>
  ModelTpl<T> cast() const {
    ModelTpl<T> m;
    m.n = n;
    for (int i = 0; i < n; ++i) {
      m.R_placement[i] = R_placement[i].template cast<T>();
      m.p_placement[i] = p_placement[i].template cast<T>();
      m.mass[i] = T(mass[i]);
      m.com[i] = com[i].template cast<T>();
      m.first_moment[i] = first_moment[i].template cast<T>();
      m.inertia_origin[i] = inertia_origin[i].template cast<T>();
    }
    m.gravity = gravity.template cast<T>();
    m.drive_train = drive_train;
    for (int i = 0; i < n; ++i) {
      m.armature[i] = T(armature[i]);
      m.viscous[i] = T(viscous[i]);
      m.coulomb[i] = T(coulomb[i]);
    }
    m.coulomb_velocity = T(coulomb_velocity);
    return m;
  }
};

template <class S>
struct DataTpl {
  // Per body i (0-based), written by the passes of algorithms.hxx:
  std::array<Mat3T<S>, kMaxDof> R;       // body i -> body i-1 (or base) rotation at q
  std::array<Vec3T<S>, kMaxDof> omega;   // angular velocity, body frame
  std::array<Vec3T<S>, kMaxDof> domega;  // angular acceleration, body frame
  std::array<Vec3T<S>, kMaxDof> acc;     // linear acceleration of the body origin (gravity folded in)
  std::array<Vec3T<S>, kMaxDof> force;   // force transmitted through joint i, body frame
  std::array<Vec3T<S>, kMaxDof> moment;  // moment transmitted through joint i, about the body origin
  // Composite rigid bodies (CRBA): mass, first moment, inertia about the body origin.
  std::array<S, kMaxDof> mc;
  std::array<Vec3T<S>, kMaxDof> hc;
  std::array<Mat3T<S>, kMaxDof> Ic;
  // World poses (forward kinematics).
  std::array<Mat3T<S>, kMaxDof> R_world;
  std::array<Vec3T<S>, kMaxDof> p_world;
  // Results: one field per algorithm (as Pinocchio's data.tau / nle / g / M), so that one
  // call never overwrites another's result. Each has model.n entries after its call.
  VecNT<S> tau;  // rnea: D(q) q'' + h(q, q'), N m
  VecNT<S> nle;  // bias_torque: h(q, q') = Coriolis, centrifugal, gravity (and friction), N m
  VecNT<S> g;    // gravity_torque: g(q), N m
  MatNT<S> D;    // mass_matrix: D(q) (with the armature on its diagonal), kg m^2
  VecNT<S> ddq;  // forward_dynamics: q'' = D^-1 (tau - h), rad/s^2
  MatNT<S> L;    // forward_dynamics: Cholesky factor of D (lower triangle)
  explicit DataTpl(int n = kMaxDof) : tau(n), nle(n), g(n), D(n, n), ddq(n), L(n, n) {}
};

using Model = ModelTpl<double>;
using Data = DataTpl<double>;

/// The engine's model of a description (no perturbation: see `perturbed`).
Model build_model(const RobotDescription& robot);

}  // namespace cdcsynth
