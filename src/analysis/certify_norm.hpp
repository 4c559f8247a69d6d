#pragma once
// Proven upper bounds of spectral norms (internal to the certified bounds).
#include "cdcsynth/dynamics/interval_algorithms.hpp"

namespace cdcsynth {

/// sigma >= ||C||_2 for a double matrix: sigma slightly above the computed largest singular
/// value, accepted only when sigma^2 I - C^T C is proven positive definite by interval
/// Cholesky; otherwise the Frobenius norm (rounded up), which is always >= ||C||_2.
double spectral_upper(const MatN& C);

/// An upper bound of ||A||_2 over every A in an interval matrix:
/// ||A|| <= ||mid|| + ||A - mid|| <= ||mid|| + || rad || (rad entrywise, non-negative).
double spectral_upper(const MatNT<Interval>& A);

}  // namespace cdcsynth

namespace cdcsynth {

/// An upper bound of max over ||z|| <= 1 of ||a + B z||_2 (the term of (34) affine in s,
/// handled exactly instead of covering the s-ball by boxes), and a maximiser in `argmax`.
/// For every lambda > lambda_max(B^T B), with H = B^T B and g = B^T a,
///   ||a + B z||^2 <= a^T a + lambda ||z||^2 + g^T (lambda I - H)^-1 g
/// (the difference is ||(lambda I - H)^(1/2) z - (lambda I - H)^(-1/2) g||^2 >= 0);
/// lambda is chosen near the minimiser (the secular equation ||(lambda I - H)^-1 g|| = 1)
/// and the right side evaluated in interval arithmetic, with lambda I - H proven positive
/// definite by interval Cholesky. Fallback: ||a|| + ||B||.
double ball_affine_upper(const VecN& a, const MatN& B, VecN& argmax);

}  // namespace cdcsynth
