#pragma once
// Proven upper bounds of spectral norms (internal to the certified bounds).
#include "cdcsynth/dynamics/interval_algorithms.hpp"
#include <vector>

namespace cdcsynth {

/// sigma >= ||C||_2 for a double matrix: sigma slightly above the computed largest singular
/// value, accepted only when sigma^2 I - C^T C is proven positive definite by interval
/// Cholesky; otherwise the Frobenius norm (rounded up), which is always >= ||C||_2.
double spectral_upper(const MatN& C);
/// The same for any rows x cols matrix (the Gram matrix of the smaller side is used; wider
/// than kMaxDof on both sides: the Frobenius norm).
double spectral_upper_rect(const Eigen::MatrixXd& C);

/// An upper bound of ||A||_2 over every A in an interval matrix:
/// ||A|| <= ||mid|| + ||A - mid|| <= ||mid|| + || rad || (rad entrywise, non-negative).
double spectral_upper(const MatNT<Interval>& A);

/// An upper bound of max ||a + sum_b J_b w_b||_2 over ||w_b||_2 <= 1 for every block b, the
/// blocks being the column ranges [starts[b], starts[b+1]) of J (a scalar block is a box
/// coordinate scaled by its half-width, a wider one a ball). The dual form: for every unit
/// direction u, u^T(a + J w) <= u^T a + sum_b ||J_b^T u|| and, for every lambda_b > 0,
/// 2 ||x|| <= lambda_b + ||x||^2 / lambda_b; so with M = sum_b J_b J_b^T / lambda_b and
/// I - M positive definite,
///   ||a + J w||^2 = max_u (2 u^T (a + J w) - u^T u) <= sum_b lambda_b + a^T (I - M)^-1 a.
/// The lambda_b are chosen by a fixed-point iteration (lambda_b = ||J_b^T y||, y = (I - M)^-1 a,
/// the stationarity condition); the right side is evaluated in interval arithmetic with I - M
/// proven positive definite by interval Cholesky. Fallback: ||a|| + sum_b ||J_b||.
/// `argmax` (the columns' w) receives the maximiser of the linear model: w_b = J_b^T y / ||J_b^T y||.
double blocks_affine_upper(const VecN& a, const Eigen::MatrixXd& J, const std::vector<int>& starts,
                           Eigen::VectorXd& argmax);

}  // namespace cdcsynth
