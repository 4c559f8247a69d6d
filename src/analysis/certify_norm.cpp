// Spectral-norm upper bounds; see certify_norm.hpp. Built with -ffp-contract=off.
#include "certify_norm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cdcsynth {

double spectral_upper_rect(const Eigen::MatrixXd& C0) {
  // ||C|| = ||C^T||: work with the Gram matrix of the smaller dimension (at most kMaxDof
  // whenever one side is the robot's joints).
  const Eigen::MatrixXd C = C0.rows() < C0.cols() ? Eigen::MatrixXd(C0.transpose()) : C0;
  const int m = static_cast<int>(C.cols());
  Interval fro(0.0);
  for (int i = 0; i < C.rows(); ++i)
    for (int j = 0; j < m; ++j) fro += sqr(Interval(C(i, j)));
  const double fro_up = sqrt(fro).hi;
  if (!(fro_up > 0) || m > kMaxDof) return fro_up;  // 0, not finite, or too wide: Frobenius
  const Eigen::MatrixXd G = C.transpose() * C;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G, Eigen::EigenvaluesOnly);
  const double s = std::sqrt(std::max(0.0, es.eigenvalues()(m - 1))) * (1 + 1e-9) + fro_up * 1e-12;
  if (!(s < fro_up)) return fro_up;
  // sigma^2 I - C^T C, every entry enclosed; success of the interval Cholesky proves every
  // symmetric member (the exact one among them) positive definite, so sigma > ||C||_2.
  MatNT<Interval> P(m, m), L(m, m);
  const Interval s2 = sqr(Interval(s));
  for (int i = 0; i < m; ++i)
    for (int j = 0; j <= i; ++j) {
      Interval acc(0.0);
      for (int k = 0; k < C.rows(); ++k) acc += Interval(C(k, i)) * Interval(C(k, j));
      P(i, j) = P(j, i) = (i == j ? s2 : Interval(0.0)) - acc;
    }
  return interval_cholesky(P, L) ? s : fro_up;
}

double spectral_upper(const MatN& C) { return spectral_upper_rect(Eigen::MatrixXd(C)); }

double spectral_upper(const MatNT<Interval>& A) {
  const int n = static_cast<int>(A.rows());
  MatN mid(n, A.cols()), rad(n, A.cols());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < A.cols(); ++j) {
      const Interval& a = A(i, j);
      if (!a.finite()) return std::numeric_limits<double>::infinity();
      mid(i, j) = a.mid();
      // |a - mid| <= max(hi - mid, mid - lo), rounded up
      rad(i, j) = std::max((Interval(a.hi) - Interval(mid(i, j))).hi,
                           (Interval(mid(i, j)) - Interval(a.lo)).hi);
    }
  return (Interval(spectral_upper(mid)) + Interval(spectral_upper(rad))).hi;
}

}  // namespace cdcsynth

namespace cdcsynth {

double blocks_affine_upper(const VecN& a, const Eigen::MatrixXd& J, const std::vector<int>& starts,
                           Eigen::VectorXd& argmax) {
  const int n = static_cast<int>(a.size());
  const int nb = static_cast<int>(starts.size()) - 1;
  argmax = Eigen::VectorXd::Zero(J.cols());
  auto block = [&](int b) { return J.middleCols(starts[b], starts[b + 1] - starts[b]); };
  // The fallback, always valid: ||a|| + sum_b ||J_b||_2 (triangle inequality).
  Interval fallback(0.0), norm_a(0.0);
  for (int i = 0; i < n; ++i) norm_a += sqr(Interval(a[i]));
  fallback = sqrt(norm_a);
  std::vector<double> fro(nb, 0.0);
  double S = 0;
  for (int b = 0; b < nb; ++b) {
    fro[b] = block(b).norm();
    S += fro[b];
    fallback += Interval(spectral_upper_rect(block(b)));
  }
  if (!(S > 0)) return fallback.hi;  // no block moves n: the bound is ||a||
  // Starting point, feasible by construction: M <= sum_b ||J_b||_F^2 / lambda_b I < I.
  std::vector<double> lam(nb), best_lam;
  for (int b = 0; b < nb; ++b)
    lam[b] = fro[b] > 0 ? (block(b).transpose() * a).norm() + fro[b] * S * (1 + 1e-6) : 0.0;
  double best = std::numeric_limits<double>::infinity();
  VecN y = a, best_y = a;
  MatN Q(n, n);
  for (int it = 0; it < 40; ++it) {
    Q.setIdentity();
    double sum = 0;
    for (int b = 0; b < nb; ++b)
      if (lam[b] > 0) Q.noalias() -= block(b) * block(b).transpose() / lam[b], sum += lam[b];
    const Eigen::LLT<MatN> llt(Q);
    bool ok = llt.info() == Eigen::Success;
    double phi = 0;
    if (ok) {
      y = llt.solve(a);
      phi = sum + a.dot(y);
      ok = std::isfinite(phi) && phi > 0;
    }
    if (ok && phi < best) {
      const bool small_step = phi > best * (1 - 1e-9);
      best = phi, best_lam = lam, best_y = y;
      if (small_step) break;
    } else {
      // Infeasible or worse: step back towards the best point (larger lambda is always safer).
      if (best_lam.empty()) break;
      for (int b = 0; b < nb; ++b) lam[b] = 0.5 * (lam[b] + best_lam[b]) * 1.01;
      continue;
    }
    // Fixed point of the stationarity condition, damped (geometric mean).
    for (int b = 0; b < nb; ++b)
      if (fro[b] > 0) {
        const double target = std::max((block(b).transpose() * y).norm(), 1e-9 * fro[b] * S);
        lam[b] = std::sqrt(lam[b] * target);
      }
  }
  if (best_lam.empty()) return fallback.hi;
  for (int b = 0; b < nb; ++b) {
    const Eigen::VectorXd w = block(b).transpose() * best_y;
    const double nw = w.norm();
    if (nw > 0) argmax.segment(starts[b], w.size()) = w / nw;
  }
  // Rigorous evaluation of sum_b lambda_b + a^T (I - M)^-1 a at the chosen lambda.
  MatNT<Interval> P(n, n), L(n, n);
  VecNT<Interval> sol(n);
  Interval total(0.0);
  for (int b = 0; b < nb; ++b) total += Interval(best_lam[b]);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      Interval acc(i == j ? 1.0 : 0.0);
      for (int b = 0; b < nb; ++b) {
        if (!(best_lam[b] > 0)) continue;
        Interval dot(0.0);
        for (int c = starts[b]; c < starts[b + 1]; ++c) dot += Interval(J(i, c)) * Interval(J(j, c));
        acc -= dot / Interval(best_lam[b]);
      }
      P(i, j) = P(j, i) = acc;
    }
  if (!interval_cholesky(P, L)) return fallback.hi;
  for (int i = 0; i < n; ++i) sol[i] = Interval(a[i]);
  interval_cholesky_solve(L, sol);
  for (int i = 0; i < n; ++i) total += Interval(a[i]) * sol[i];
  if (!(total.hi >= 0) || !std::isfinite(total.hi)) return fallback.hi;
  return std::min(fallback.hi, sqrt(Interval(std::max(0.0, total.lo), total.hi)).hi);
}

}  // namespace cdcsynth
