#pragma once
// Definitions of the templated rigid-body algorithms (see algorithms.hpp). The inverse
// dynamics is the recursive Newton-Euler of Luh, Walker and Paul (1980) in 3-vector form,
// as in Craig's "Introduction to Robotics" ch. 6 (not Featherstone's spatial-vector form):
// body i's frame has its origin on joint axis i, the joint turns about the body z axis,
// R[i] maps body-i coordinates to the parent's, p_placement[i] is body i's origin in the
// parent frame; forces and moments are taken about body origins, so each body enters by
// its mass, first moment m c and inertia about its origin. The mass matrix is Walker and
// Orin's composite-rigid-body method (1982) in the same 3-vector form.
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "cdcsynth/dynamics/algorithms.hpp"

namespace cdcsynth {
namespace detail {

/// Argument size check at every public entry (as Pinocchio's PINOCCHIO_CHECK_ARGUMENT_SIZE):
/// a vector of the wrong length is a programming error, reported, never read past its end.
template <class V>
inline void check_size(const char* function, const char* argument, const V& x, int n) {
  if (x.size() != n)
    throw std::invalid_argument(std::string(function) + ": " + argument + " has " +
                                std::to_string(x.size()) + " entries; the model has " +
                                std::to_string(n) + " joints");
}

using std::cos;
using std::sin;

template <class S>
inline void sin_cos(const S& q, S& s, S& c) {
  s = sin(q);
  c = cos(q);
}
inline void sin_cos(double q, double& s, double& c) { ::sincos(q, &s, &c); }  // one call, not two

/// R = R_placement * Rz(q), written out column by column (Rz leaves the z column alone).
template <class S>
inline void joint_rotation(const Mat3T<S>& Rp, const S& q, Mat3T<S>& R) {
  S c, s;
  sin_cos(q, s, c);
  R.col(0) = c * Rp.col(0) + s * Rp.col(1);
  R.col(1) = c * Rp.col(1) - s * Rp.col(0);
  R.col(2) = Rp.col(2);
}

/// data.R[i] = R_placement[i] Rz(q_i) for every joint.
template <class S>
inline void update_rotations(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q) {
  for (int i = 0; i < model.n; ++i) joint_rotation(model.R_placement[i], q[i], data.R[i]);
}

/// x^2. The interval scalars overload it (cdcsynth::square in interval_algorithms.hpp, found
/// by argument-dependent lookup) with an enclosure that is >= 0: x * x of an interval that
/// contains 0 has a negative lower end, and sqrt of it would be NaN.
template <class S>
inline S square(const S& x) {
  return x * x;
}

/// Joint i's friction torque at q'_i = qd: viscous plus Coulomb, the sign function
/// smoothed as qd / sqrt(qd^2 + v_s^2) (odd, |.| < 1, within 1 % of sign(qd) beyond
/// 7 v_s; sqrt rather than tanh so that every scalar type the engine runs on has it).
template <class S>
inline S friction_torque(const ModelTpl<S>& model, int i, const S& qd) {
  using std::sqrt;
  const S& vs = model.coulomb_velocity;
  return model.viscous[i] * qd + model.coulomb[i] * (qd / sqrt(square(qd) + square(vs)));
}

/// Newton-Euler passes on up-to-date data.R, with optional velocity and acceleration (null:
/// zero); gravity always acts. The joint torques are written to `out` (model.n entries).
template <class S>
void rnea_passes(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>* v,
                 const VecNT<S>* a, VecNT<S>& out) {
  const int n = model.n;
  out.resize(n);
  const Vec3T<S> z(S(0), S(0), S(1));
  // Forward pass: velocities and accelerations from the base out. The base "accelerates"
  // at -g so that gravity reaches every body without a separate term.
  for (int i = 0; i < n; ++i) {
    const Mat3T<S>& R = data.R[i];
    const Vec3T<S>& p = model.p_placement[i];
    const S qd = v ? (*v)[i] : S(0);
    const S qdd = a ? (*a)[i] : S(0);
    if (i == 0) {
      data.omega[0] = z * qd;
      data.domega[0] = z * qdd;
      data.acc[0] = -(R.transpose() * model.gravity);
    } else {
      const Vec3T<S>& wp = data.omega[i - 1];
      const Vec3T<S>& dwp = data.domega[i - 1];
      const Vec3T<S> w = R.transpose() * wp;
      data.omega[i] = w + z * qd;
      // w x (z qd) = qd (w_y, -w_x, 0)
      data.domega[i] = R.transpose() * dwp + Vec3T<S>(w.y() * qd, -w.x() * qd, qdd);
      data.acc[i] = R.transpose() * (data.acc[i - 1] + dwp.cross(p) + wp.cross(wp.cross(p)));
    }
    const Vec3T<S>& w = data.omega[i];
    const Vec3T<S>& dw = data.domega[i];
    const Vec3T<S>& h = model.first_moment[i];
    const Mat3T<S>& I = model.inertia_origin[i];
    // Net force and moment about the body origin (Newton-Euler at a point that is not the
    // centre of mass): F = m a + dw x h + w x (w x h), N = I dw + w x I w + h x a.
    data.force[i] = model.mass[i] * data.acc[i] + dw.cross(h) + w.cross(w.cross(h));
    data.moment[i] = I * dw + w.cross(I * w) + h.cross(data.acc[i]);
  }
  // Backward pass: each joint carries its body's force plus everything outboard.
  for (int i = n - 1; i >= 0; --i) {
    if (i + 1 < n) {
      const Vec3T<S> fc = data.R[i + 1] * data.force[i + 1];
      data.force[i] += fc;
      data.moment[i] += data.R[i + 1] * data.moment[i + 1] + model.p_placement[i + 1].cross(fc);
    }
    out[i] = data.moment[i].z();
  }
  if (model.drive_train)
    for (int i = 0; i < n; ++i) {
      if (a) out[i] += model.armature[i] * (*a)[i];
      if (v) out[i] += friction_torque(model, i, (*v)[i]);
    }
}

}  // namespace detail

template <class S>
const VecNT<S>& rnea(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q,
                     const VecNT<S>& v, const VecNT<S>& a) {
  detail::check_size("rnea", "q", q, model.n);
  detail::check_size("rnea", "v", v, model.n);
  detail::check_size("rnea", "a", a, model.n);
  detail::update_rotations(model, data, q);
  detail::rnea_passes(model, data, &v, &a, data.tau);
  return data.tau;
}

template <class S>
const VecNT<S>& bias_torque(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q,
                            const VecNT<S>& v) {
  detail::check_size("bias_torque", "q", q, model.n);
  detail::check_size("bias_torque", "v", v, model.n);
  detail::update_rotations(model, data, q);
  detail::rnea_passes(model, data, &v, static_cast<const VecNT<S>*>(nullptr), data.nle);
  return data.nle;
}

template <class S>
const VecNT<S>& gravity_torque(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q) {
  detail::check_size("gravity_torque", "q", q, model.n);
  detail::update_rotations(model, data, q);
  detail::rnea_passes(model, data, static_cast<const VecNT<S>*>(nullptr),
                      static_cast<const VecNT<S>*>(nullptr), data.g);
  return data.g;
}

namespace detail {

/// Composite-rigid-body algorithm on up-to-date data.R.
template <class S>
void crba_passes(const ModelTpl<S>& model, DataTpl<S>& data) {
  const int n = model.n;
  data.D.resize(n, n);
  for (int i = 0; i < n; ++i) {
    data.mc[i] = model.mass[i];
    data.hc[i] = model.first_moment[i];
    data.Ic[i] = model.inertia_origin[i];
  }
  // Composite inertias, tip to base: express body i's composite about the parent origin.
  //   h' = R h + m p,   I' = R I R^T - [Rh][p] - [p][Rh] - m [p][p]
  // and since [a][b] = b a^T - (a.b) 1, with u = Rh + m p / 2:
  //   I' = R I R^T - (p u^T + u p^T) + 2 (p.u) 1   (three outer products instead of three 3x3 products)
  for (int i = n - 1; i > 0; --i) {
    const Mat3T<S>& R = data.R[i];
    const Vec3T<S>& p = model.p_placement[i];
    const Vec3T<S> hr = R * data.hc[i];
    Mat3T<S> shifted;
    if constexpr (std::is_arithmetic<S>::value) {
      const Vec3T<S> u = hr + S(0.5) * data.mc[i] * p;
      shifted = R * data.Ic[i] * R.transpose() - p * u.transpose() - u * p.transpose();
      shifted.diagonal().array() += S(2) * p.dot(u);
    } else {
      // Enclosures (interval scalars): the same shift written per entry, so that no entry
      // subtracts two enclosures of one quantity (the diagonal's -2 p_i u_i + 2 p.u would
      // widen by 4 |p_i| rad u_i, a large payload's mass times the offset along the axis):
      //   I'_ii += 2 sum_{l != i} p_l hr_l + m sum_{l != i} p_l^2,  I'_ij -= p_i hr_j + hr_i p_j + m p_i p_j
      shifted = R * data.Ic[i] * R.transpose();
      const S& m = data.mc[i];
      for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        shifted(a, a) += S(2) * (p[b] * hr[b] + p[c] * hr[c]) + m * (square(p[b]) + square(p[c]));
        const S off = -(p[a] * hr[b] + hr[a] * p[b]) - m * (p[a] * p[b]);
        shifted(a, b) += off;
        shifted(b, a) += off;
      }
    }
    data.mc[i - 1] += data.mc[i];
    data.hc[i - 1] += hr + data.mc[i] * p;
    data.Ic[i - 1] += shifted;
  }
  // Column i: the spatial force needed to accelerate composite i about joint i,
  // f = z x h_c, n = I_c z, carried inwards to each ancestor j: D(j, i) = n_j . z.
  for (int i = 0; i < n; ++i) {
    Vec3T<S> f(-data.hc[i].y(), data.hc[i].x(), S(0));
    Vec3T<S> m = data.Ic[i].col(2);
    data.D(i, i) = m.z();
    for (int j = i; j > 0; --j) {
      f = data.R[j] * f;
      m = data.R[j] * m + model.p_placement[j].cross(f);
      data.D(j - 1, i) = m.z();
      data.D(i, j - 1) = m.z();
    }
  }
  // The rotors' reflected inertia J_m G^2 turns with the joint only: D's diagonal.
  if (model.drive_train)
    for (int i = 0; i < n; ++i) data.D(i, i) += model.armature[i];
}

}  // namespace detail

template <class S>
const MatNT<S>& mass_matrix(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q) {
  detail::check_size("mass_matrix", "q", q, model.n);
  detail::update_rotations(model, data, q);
  detail::crba_passes(model, data);
  return data.D;
}

template <class S>
void forward_kinematics(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q) {
  detail::check_size("forward_kinematics", "q", q, model.n);
  for (int i = 0; i < model.n; ++i) {
    detail::joint_rotation(model.R_placement[i], q[i], data.R[i]);
    if (i == 0) {
      data.R_world[0] = data.R[0];
      data.p_world[0] = model.p_placement[0];
    } else {
      data.R_world[i] = data.R_world[i - 1] * data.R[i];
      data.p_world[i] = data.R_world[i - 1] * model.p_placement[i] + data.p_world[i - 1];
    }
  }
}

template <class S>
S potential_energy(const ModelTpl<S>& model, DataTpl<S>& data, const VecNT<S>& q) {
  forward_kinematics(model, data, q);
  S v = S(0);
  for (int i = 0; i < model.n; ++i)
    v -= model.mass[i] * model.gravity.dot(data.R_world[i] * model.com[i] + data.p_world[i]);
  return v;
}

}  // namespace cdcsynth
