// Spectral-norm upper bounds; see certify_norm.hpp. Built with -ffp-contract=off.
#include "certify_norm.hpp"

#include <Eigen/Eigenvalues>

namespace cdcsynth {

double spectral_upper(const MatN& C) {
  const int n = static_cast<int>(C.rows());
  Interval fro(0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < C.cols(); ++j) fro += sqr(Interval(C(i, j)));
  const double fro_up = sqrt(fro).hi;
  if (!(fro_up > 0)) return fro_up;  // 0, or not finite
  const MatN G = C.transpose() * C;
  const Eigen::SelfAdjointEigenSolver<MatN> es(G, Eigen::EigenvaluesOnly);
  const double s = std::sqrt(std::max(0.0, es.eigenvalues()(n - 1))) * (1 + 1e-9) + fro_up * 1e-12;
  if (!(s < fro_up)) return fro_up;
  // sigma^2 I - C^T C, every entry enclosed; success of the interval Cholesky proves every
  // symmetric member (the exact one among them) positive definite, so sigma > ||C||_2.
  MatNT<Interval> P(n, n), L(n, n);
  const Interval s2 = sqr(Interval(s));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      Interval acc(0.0);
      for (int k = 0; k < C.rows(); ++k) acc += Interval(C(k, i)) * Interval(C(k, j));
      P(i, j) = P(j, i) = (i == j ? s2 : Interval(0.0)) - acc;
    }
  return interval_cholesky(P, L) ? s : fro_up;
}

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

double ball_affine_upper(const VecN& a, const MatN& B, VecN& argmax) {
  const int n = static_cast<int>(B.cols());
  const MatN H = B.transpose() * B;
  const VecN g = B.transpose() * a;
  const Eigen::SelfAdjointEigenSolver<MatN> es(H);
  const VecN& lam = es.eigenvalues();
  const VecN gh = es.eigenvectors().transpose() * g;
  const double lmax = std::max(0.0, lam(n - 1));
  double fallback = 0;
  {
    Interval na(0.0);
    for (int i = 0; i < a.size(); ++i) na += sqr(Interval(a[i]));
    fallback = (sqrt(na) + Interval(spectral_upper(B))).hi;
  }
  // psi(l) = sum gh_i^2 / (l - lam_i)^2 decreases from +inf (or a finite value in the
  // "hard case") to 0 on (lmax, inf); the minimiser of phi solves psi = 1.
  auto psi = [&](double l) {
    double s = 0;
    for (int i = 0; i < n; ++i) s += gh[i] * gh[i] / ((l - lam[i]) * (l - lam[i]));
    return s;
  };
  const double scale = lmax + g.norm() + 1e-300;
  double lo = lmax + 1e-12 * scale, hi = lmax + g.norm() + 1e-9 * scale;
  if (psi(lo) > 1) {
    for (int it = 0; it < 200 && hi - lo > 1e-13 * scale; ++it) {
      const double m = 0.5 * (lo + hi);
      (psi(m) > 1 ? lo : hi) = m;
    }
  }
  const double l = hi;
  // The maximiser direction: (l I - H)^-1 g, normalised (the top eigenvector if g = 0).
  VecN w = VecN::Zero(n);
  for (int i = 0; i < n; ++i) w[i] = gh[i] / (l - lam[i]);
  VecN z = es.eigenvectors() * w;
  if (!(z.norm() > 1e-300)) z = es.eigenvectors().col(n - 1);
  argmax = z / z.norm();
  // Rigorous evaluation of a^T a + l + g^T (l I - H)^-1 g.
  MatNT<Interval> P(n, n), L(n, n);
  VecNT<Interval> gi(n), sol(n);
  for (int i = 0; i < n; ++i) {
    Interval gacc(0.0);
    for (int k = 0; k < B.rows(); ++k) gacc += Interval(B(k, i)) * Interval(a[k]);
    gi[i] = gacc;
    for (int j = 0; j <= i; ++j) {
      Interval acc(0.0);
      for (int k = 0; k < B.rows(); ++k) acc += Interval(B(k, i)) * Interval(B(k, j));
      P(i, j) = P(j, i) = (i == j ? Interval(l) : Interval(0.0)) - acc;
    }
  }
  if (!interval_cholesky(P, L)) return fallback;
  sol = gi;
  interval_cholesky_solve(L, sol);
  Interval total = Interval(l);
  for (int i = 0; i < n; ++i) total += gi[i] * sol[i];
  for (int i = 0; i < a.size(); ++i) total += sqr(Interval(a[i]));
  return std::min(fallback, sqrt(total).hi);
}

}  // namespace cdcsynth
