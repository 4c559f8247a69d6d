#pragma once
// Proven upper bounds of spectral norms (internal to the certified bounds).
#include "cdcsynth/dynamics/interval_algorithms.hpp"
#include <algorithm>
#include <vector>

namespace cdcsynth {

/// max |x - m| over x in g, rounded up: the radius about a chosen centre m (Interval's half-width
/// does not cover g about its rounded midpoint).
inline double radius_about(const Interval& g, double m) {
  return std::max((Interval(g.hi) - Interval(m)).hi, (Interval(m) - Interval(g.lo)).hi);
}

/// mid and rad (about mid, rounded up) of an interval matrix; false when an entry is not finite.
bool mid_rad(const MatNT<Interval>& A, MatN& mid, MatN& rad);

/// sigma >= ||C||_2 for a double matrix: sigma slightly above the computed largest singular
/// value, accepted only when sigma^2 I - C^T C is proven positive definite by interval
/// Cholesky; otherwise the Frobenius norm (rounded up), which is always >= ||C||_2.
double spectral_upper(const MatN& C);
/// The same for any rows x cols matrix (the Gram matrix of the smaller side is used; wider
/// than kMaxDof on both sides: the Frobenius norm).
double spectral_upper_rect(const Eigen::MatrixXd& C);

/// An enclosure of the eigenvalues of every symmetric matrix in a symmetric interval matrix A:
/// [lambda_min(mid) - ||rad||_2, lambda_max(mid) + ||rad||_2] (Weyl), each end of mid's spectrum
/// proven by interval Cholesky of sigma I - mid (or mid - sigma I); otherwise +-||A||_2.
Interval symmetric_eigen_range(const MatNT<Interval>& A);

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
/// An upper bound of max ||A0 + sum_k w_k r_k J_k||_2 over w in [-1, 1]^m, first-order exact
/// when A0's largest singular value is simple. With H the symmetric dilation [[0, A], [A^T, 0]]
/// (largest eigenvalue ||A||_2) and x = (u; v)/sqrt(2) from A0's top singular pair, every unit
/// y = alpha x + beta z (z orthogonal to x) has y^T H y <= lambda_max([[a, g], [g, d]]), with
/// a >= x^T H x (maximised exactly over the box: linear in w), g >= ||(I - x x^T) H x|| and
/// d >= z^T H z (the rest of A0's spectrum plus sum_k r_k ||J_k||_F). So the bound exceeds
/// sigma_1 + sum_k r_k |u^T J_k v| only by O(g^2 / (sigma_1 - sigma_2)). All in interval arithmetic.
/// `sign` receives the vertex that maximises the linear part (sign of u^T J_k v), `smear` each
/// coordinate's share of the excess over a (for the choice of the coordinate to split).
/// With `balls` (groups of coordinates k whose z_k = centre_k + w_k r_k also satisfy
/// sum_{k in B} z_k^2 <= 1, the set's balls), a is also maximised over each ball instead of its
/// box: x^T H x's part in B is sum_{k in B} (z_k - centre_k) q_k <= -sum_B centre_k q_k + ||q_B||_2
/// (q_k = x^T F_k x), the smaller of that and sum_B r_k |q_k| kept per ball; exact for the linear
/// part where the box sits on the sphere, where the box's corner lies outside the ball.
double matrix_affine_upper(const MatN& A0, const std::vector<MatN>& J, const double* r, double* sign,
                           double* smear, const std::vector<std::vector<int>>* balls = nullptr,
                           const double* centre = nullptr);

/// Where f(z) = ||dD(z)||_2 is monotone on a box, for dD(z) in A0 + sum_k (z_k - c_k) J_k + rho
/// (|z_k - c_k| <= r_k, |rho| <= Rm entrywise) with d dD / d z_k in J_k +- RG_k (entrywise) on
/// the whole box: dir[k] = +1 where f is increasing in z_k, -1 where decreasing, 0 where
/// neither is proven. The argument (docs/analysis.md §4a, "Monotonicity"): f is the largest
/// eigenvalue of the dilation H(z), so by Danskin's theorem its one-sided derivative along z_k
/// is the largest y^T F_k y over H(z)'s top unit eigenvectors y (F_k the dilation of
/// d dD / d z_k). Every such y is within an angle theta of x = (u; v)/|(u; v)| (A0's top
/// singular pair): with a_lo <= x^T H(z) x, g >= ||(I - x x^T) H(z) x|| and d >= w^T H(z) w for
/// unit w orthogonal to x, lambda_max >= x^T H x gives tan theta <= 2 g / (a_lo - d) when a_lo > d;
/// and y^T F_k y is then bounded below (or above) by its value at x less the angle's effect.
void matrix_norm_monotone(const MatN& A0, const std::vector<MatN>& J, const std::vector<MatN>& RG,
                          const double* r, const MatN& Rm, int* dir);

/// An upper bound of max over |z_j| <= 1 of -sum_i u_i z^T N_i z (the N_inf bound's quadratic part
/// -D^-1 Gamma[e', e'] for the sign pattern u): with P = -sum_i u_i N_i (interval, symmetric),
/// sum_j max(0, P_jj) + sum_{j != k} |P_jk|, since z_j^2 is in [0, 1] and z_j z_k in [-1, 1]; for
/// n <= 4 also the maximum over the vertices of z^T P' z (P' = P with its diagonal raised to >= 0,
/// convex in each z_j, so maximal at a vertex), whichever is smaller.
Interval quadratic_pattern_upper(const std::vector<MatNT<Interval>>& N, const double* u);
/// The same from the pattern's matrix P = quadratic_pattern_matrix(N, u), formed once per pattern.
Interval quadratic_pattern_upper(const MatNT<Interval>& P);
/// P = -sum_i u_i N_i, the quadratic form of that part for the sign pattern u.
MatNT<Interval> quadratic_pattern_matrix(const std::vector<MatNT<Interval>>& N, const double* u);

/// An upper bound q of t^T P t on the face of the box |t_a| <= 1 where g^T t + t^T P t is largest,
/// for every vector g in the interval vector `slope` and every symmetric P in the interval matrix
/// P (n <= kMaxDof), such that max over the box of (g^T t + t^T P t) <= sum_a |g_a| + q. Where
/// |slope_a| > 2 sum_b |P_ab| (smallest magnitude), the derivative g_a + 2 (P t)_a keeps slope_a's
/// sign on the whole box, so some maximiser has t_a = that sign: the fixed coordinates' block
/// enters exactly (negative diagonal included), each free coordinate with 2 |(P t_F)_a| + max(0,
/// P_aa) + sum of |P_ab| over the other free ones. With no coordinate fixed this is
/// quadratic_pattern_upper's first bound. The N_inf bound's e' part (certify.cpp).
Interval quadratic_face_upper(const MatNT<Interval>& P, const Interval* slope);

/// An upper bound of max over |t_a| <= 1 of g^T t + t^T P t, for every vector in the interval
/// vector g and every symmetric matrix in the interval matrix P (n <= kMaxDof), given
/// `quadratic` >= max over |d_a| <= 1 of d^T P d (e.g. quadratic_pattern_upper's value). The box
/// is cut into cells^n cells; on a cell with centre c and half-width rho = 1/cells, t = c + d and
///   g^T t + t^T P t = f(c) + (g + 2 P c)^T d + d^T P d <= f(c) + sum_a |g_a + 2 (P c)_a| rho + rho^2 quadratic
/// (d^T P d is homogeneous of degree 2). The N_inf bound's e' part: the linear part with the
/// quadratic one, which at the vertex the linear part favours can be far below `quadratic`.
double linear_quadratic_box_upper(const Interval* g, const MatNT<Interval>& P, double quadratic, int cells);

double blocks_affine_upper(const VecN& a, const Eigen::MatrixXd& J, const std::vector<int>& starts,
                           Eigen::VectorXd& argmax);

/// An upper bound of max ||a + sum_b J_b w_b + rho|| over ||w_b|| <= 1 and the box |rho_i| <= rbox_i:
/// blocks_affine_upper with the box as n one-column blocks rbox_i e_i (the same set exactly).
/// Mostly below the dual form's core plus ||rbox||_2 (the core's maximising direction rarely
/// meets every row's remainder at once), but not always: with n more blocks the dual's
/// relaxation can be looser, so a caller keeps the smaller. `argmax` holds the w_b part.
double blocks_affine_box_upper(const VecN& a, const Eigen::MatrixXd& J, const std::vector<int>& starts,
                               const VecN& rbox, Eigen::VectorXd& argmax);

}  // namespace cdcsynth
