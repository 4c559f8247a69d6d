#pragma once
// The simulation's hot path: forward dynamics (3) q'' = D(q)^-1 (tau - h(q, q')) and the
// classical RK4 step built on it, specialised at compile time on the joint count and
// written for one robot's frames (src/dynamics/forward_kernel.cpp). It computes the same
// function as `forward_dynamics` (algorithms.hpp), to rounding; the generic engine stays
// the reference the tests compare it with.
//
// What makes it faster than the generic engine, without changing what is computed:
//  - each body frame is turned about its own joint axis once, at construction, so that
//    every placement becomes Rx(alpha) Rz(phi) (the Denavit-Hartenberg form, found for
//    any chain by a ZXZ decomposition): a joint transform is then two plane rotations
//    instead of a 3x3 product, and the inertia shift of the CRBA two symmetric plane
//    rotations instead of R I R^T;
//  - twists of 0, 90 and 180 degrees are exact index swaps, dispatched once a joint;
//  - one set of joint sines and cosines serves the bias (RNEA with q'' = 0) and D (CRBA),
//    and inside RK4 they follow from the previous angles by the addition theorem;
//  - what body 0 cannot contribute (it has no angular acceleration in the bias pass) and,
//    when the first two joint axes meet, every lever arm across joint 1 are left out;
//  - D is factored as L diag(d) L^T, one division a column and no square root;
//  - fixed-size state and fully unrolled joint loops, so everything stays in registers.
#include <memory>

#include "cdcsynth/dynamics/model.hpp"

namespace cdcsynth {

class ForwardKernel {
 public:
  explicit ForwardKernel(const Model& model);
  ~ForwardKernel();
  ForwardKernel(const ForwardKernel&) = delete;
  ForwardKernel& operator=(const ForwardKernel&) = delete;

  int dof() const { return n_; }
  /// q'' (rad/s^2) for q (rad), q' (rad/s), tau (N m); arrays of dof() doubles.
  /// Throws NumericalError when D(q) is not positive definite.
  void acceleration(const double* q, const double* qd, const double* tau, double* qdd) const;
  /// `steps` classical RK4 steps of `h` seconds with tau held, updating q and q' in place.
  void rk4(double* q, double* qd, const double* tau, double h, int steps) const;

  struct Impl;

 private:
  int n_;
  std::unique_ptr<const Impl> impl_;
};

}  // namespace cdcsynth
