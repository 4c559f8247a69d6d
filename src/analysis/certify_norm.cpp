// Spectral-norm upper bounds; see certify_norm.hpp. Built with -ffp-contract=off.
#include "certify_norm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <limits>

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

bool mid_rad(const MatNT<Interval>& A, MatN& mid, MatN& rad) {
  mid.resize(A.rows(), A.cols()), rad.resize(A.rows(), A.cols());
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < A.cols(); ++j) {
      const Interval& a = A(i, j);
      if (!a.finite()) return false;
      mid(i, j) = a.mid();
      rad(i, j) = radius_about(a, mid(i, j));  // |a - mid| <= max(hi - mid, mid - lo), rounded up
    }
  return true;
}

double spectral_upper(const MatNT<Interval>& A) {
  MatN mid, rad;
  if (!mid_rad(A, mid, rad)) return std::numeric_limits<double>::infinity();
  return (Interval(spectral_upper(mid)) + Interval(spectral_upper(rad))).hi;
}

namespace {
// sigma >= lambda_max(M) for a symmetric double M: slightly above the computed largest eigenvalue,
// accepted when sigma I - M is proven positive definite by interval Cholesky; else ||M||_F.
double eigen_upper(const MatN& M) {
  const int n = static_cast<int>(M.rows());
  const Eigen::SelfAdjointEigenSolver<MatN> es(M, Eigen::EigenvaluesOnly);
  Interval fro(0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) fro += sqr(Interval(M(i, j)));
  const double f = sqrt(fro).hi;
  const double lam = es.eigenvalues()(n - 1);
  const double sigma = lam + 1e-9 * f + 1e-300;
  if (!std::isfinite(sigma) || !(sigma < f)) return f;  // ||M||_F >= ||M||_2 >= lambda_max
  MatNT<Interval> P(n, n), L(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) P(i, j) = (i == j ? Interval(sigma) : Interval(0.0)) - Interval(M(i, j));
  return interval_cholesky(P, L) ? sigma : f;
}
}  // namespace

Interval symmetric_eigen_range(const MatNT<Interval>& A) {
  const int n = static_cast<int>(A.rows());
  MatN mid, rad;
  if (!mid_rad(A, mid, rad))
    return Interval(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  mid = (0.5 * (mid + mid.transpose())).eval();  // symmetric (A is; its midpoints up to rounding)
  // the symmetrisation moves mid by at most |mid - mid^T| / 2 entrywise: into rad
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Interval d = (Interval(A(i, j).mid()) - Interval(mid(i, j)));
      rad(i, j) = (Interval(rad(i, j)) + Interval(d.mag())).hi;
    }
  const Interval r(spectral_upper(rad));
  const double hi = (Interval(eigen_upper(mid)) + r).hi;
  const double lo = (Interval(-eigen_upper(MatN(-mid))) - r).lo;
  return Interval(lo, hi);
}

}  // namespace cdcsynth

namespace cdcsynth {

double blocks_affine_upper(const VecN& a, const Eigen::MatrixXd& J, const std::vector<int>& starts,
                           Eigen::VectorXd& argmax) {
  const int n = static_cast<int>(a.size());
  const int nb = static_cast<int>(starts.size()) - 1;
  argmax = Eigen::VectorXd::Zero(J.cols());
  auto block = [&](int b) { return J.middleCols(starts[b], starts[b + 1] - starts[b]); };
  // The fallback, always valid: ||a|| + sum_b ||J_b||_2 (triangle inequality), with the
  // Frobenius norm (rounded up) for ||J_b||_2 unless the dual form fails; the spectral norms
  // (an eigenvalue problem per block) are computed only then.
  Interval norm_a(0.0);
  for (int i = 0; i < n; ++i) norm_a += sqr(Interval(a[i]));
  Interval fallback = sqrt(norm_a);
  std::vector<double> fro(nb, 0.0);
  double S = 0;
  for (int b = 0; b < nb; ++b) {
    Interval f(0.0);
    for (int c = starts[b]; c < starts[b + 1]; ++c)
      for (int i = 0; i < n; ++i) f += sqr(Interval(J(i, c)));
    fro[b] = sqrt(f).hi;
    S += fro[b];
    fallback += Interval(fro[b]);
  }
  auto spectral_fallback = [&] {
    Interval f = sqrt(norm_a);
    for (int b = 0; b < nb; ++b) f += Interval(spectral_upper_rect(block(b)));
    return f.hi;
  };
  if (!(S > 0)) return fallback.hi;  // no block moves n: the bound is ||a||
  // The choice of lambda below is plain double arithmetic (only the final evaluation is
  // rigorous), so each block's Gram matrix J_b J_b^T (lower triangle) is formed once, and
  // J^T y once per step: the blocks are mostly single columns, and per-block dynamic products
  // were a third of the tight variant's time (perf).
  std::vector<double> gram(static_cast<size_t>(nb) * n * n, 0.0);
  for (int b = 0; b < nb; ++b) {
    double* g = gram.data() + static_cast<size_t>(b) * n * n;
    for (int c = starts[b]; c < starts[b + 1]; ++c)
      for (int j = 0; j < n; ++j) {
        const double x = J(j, c);
        if (x == 0) continue;
        for (int i = j; i < n; ++i) g[j * n + i] += J(i, c) * x;
      }
  }
  auto block_norms = [&](const VecN& v, std::vector<double>& out) {
    const Eigen::VectorXd jv = J.transpose() * v;
    for (int b = 0; b < nb; ++b) out[b] = jv.segment(starts[b], starts[b + 1] - starts[b]).norm();
  };
  // Starting point, feasible by construction: M <= sum_b ||J_b||_F^2 / lambda_b I < I.
  std::vector<double> lam(nb), best_lam, norms(nb);
  block_norms(a, norms);
  for (int b = 0; b < nb; ++b) lam[b] = fro[b] > 0 ? norms[b] + fro[b] * S * (1 + 1e-6) : 0.0;
  double best = std::numeric_limits<double>::infinity();
  VecN y = a, best_y = a;
  MatN Q(n, n);
  for (int it = 0; it < 40; ++it) {
    Q.setIdentity();
    double sum = 0;
    for (int b = 0; b < nb; ++b)
      if (lam[b] > 0) {
        const double inv = 1.0 / lam[b];
        const double* g = gram.data() + static_cast<size_t>(b) * n * n;
        for (int j = 0; j < n; ++j)
          for (int i = j; i < n; ++i) Q(i, j) -= g[j * n + i] * inv;
        sum += lam[b];
      }
    const Eigen::LLT<MatN> llt(Q);  // reads the lower triangle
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
    block_norms(y, norms);
    for (int b = 0; b < nb; ++b)
      if (fro[b] > 0) {
        const double target = std::max(norms[b], 1e-9 * fro[b] * S);
        lam[b] = std::sqrt(lam[b] * target);
      }
  }
  if (best_lam.empty()) return spectral_fallback();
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
  if (!interval_cholesky(P, L)) return spectral_fallback();
  for (int i = 0; i < n; ++i) sol[i] = Interval(a[i]);
  interval_cholesky_solve(L, sol);
  for (int i = 0; i < n; ++i) total += Interval(a[i]) * sol[i];
  if (!(total.hi >= 0) || !std::isfinite(total.hi)) return spectral_fallback();
  return std::min(fallback.hi, sqrt(Interval(std::max(0.0, total.lo), total.hi)).hi);
}

double blocks_affine_box_upper(const VecN& a, const Eigen::MatrixXd& J, const std::vector<int>& starts,
                               const VecN& rbox, Eigen::VectorXd& argmax) {
  const int n = static_cast<int>(a.size());
  const int w = static_cast<int>(J.cols());
  Eigen::MatrixXd Jb = Eigen::MatrixXd::Zero(n, w + n);
  Jb.leftCols(w) = J;
  std::vector<int> sb = starts;
  for (int i = 0; i < n; ++i) {
    Jb(i, w + i) = rbox[i];
    sb.push_back(w + i + 1);
  }
  Eigen::VectorXd full;
  const double ub = blocks_affine_upper(a, Jb, sb, full);
  argmax = full.head(w);
  return ub;
}

}  // namespace cdcsynth

namespace cdcsynth {

namespace {
// For K (n x n, entries exact doubles) and x = (U; V) / nu (U, V the computed singular
// vectors, nu = ||(U; V)|| exactly, enclosed by nu2 = nu^2): with F = [[0, K], [K^T, 0]],
// q = x^T F x = 2 U^T K V / nu^2 and ||(I - x x^T) F x|| = ||(K V; K^T U) - q (U; V)|| / nu.
void dilation_terms(const MatN& K, const VecNT<Interval>& U, const VecNT<Interval>& V, const Interval& nu2,
                    Interval& q, Interval& perp) {
  const int n = static_cast<int>(K.rows());
  VecNT<Interval> KV(n), KtU(n);
  Interval uKv(0.0);
  for (int i = 0; i < n; ++i) {
    Interval a(0.0), b(0.0);
    for (int j = 0; j < n; ++j) a += Interval(K(i, j)) * V[j], b += Interval(K(j, i)) * U[j];
    KV[i] = a, KtU[i] = b;
    uKv += U[i] * a;
  }
  q = Interval(2.0) * uKv / nu2;
  Interval sq(0.0);
  for (int i = 0; i < n; ++i) sq += sqr(KV[i] - q * U[i]) + sqr(KtU[i] - q * V[i]);
  perp = sqrt(sq) / sqrt(nu2);
}

// The terms both dilation arguments start from, for x = (U; V)/nu with (U, V) A0's computed top
// singular pair: q0 = x^T H0 x, p0 = ||(I - x x^T) H0 x|| and d0 >= z^T H0 z over unit z
// orthogonal to x. H0 = dil(A0 - s1 U V^T) + s1 dil(U V^T) exactly, and z^T dil(U V^T) z =
// 2 (z1^T U)(V^T z2) = -2 (V^T z2)^2 <= 0 on x's orthogonal complement (z1^T U = -z2^T V
// there), so z^T H0 z <= ||A0 - s1 U V^T||_2. False when nu is not proven positive.
struct TopPair {
  VecNT<Interval> U, V;
  Interval nu2, q0, p0, d0;
};
bool top_pair_terms(const MatN& A0, TopPair& t) {
  const int n = static_cast<int>(A0.rows());
  const Eigen::JacobiSVD<MatN> svd(A0, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double s1 = svd.singularValues()(0);
  t.U.resize(n), t.V.resize(n);
  t.nu2 = Interval(0.0);
  for (int i = 0; i < n; ++i) {
    t.U[i] = Interval(svd.matrixU()(i, 0)), t.V[i] = Interval(svd.matrixV()(i, 0));
    t.nu2 += sqr(t.U[i]) + sqr(t.V[i]);
  }
  if (!(t.nu2.lo > 0)) return false;
  dilation_terms(A0, t.U, t.V, t.nu2, t.q0, t.p0);
  MatNT<Interval> rest(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) rest(i, j) = Interval(A0(i, j)) - Interval(s1) * t.U[i] * t.V[j];
  t.d0 = Interval(spectral_upper(rest));
  return true;
}

Interval frobenius(const MatN& A) {
  Interval acc(0.0);
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < A.cols(); ++j) acc += sqr(Interval(A(i, j)));
  return sqrt(acc);
}
}  // namespace

double matrix_affine_upper(const MatN& A0, const std::vector<MatN>& J, const double* r, double* sign,
                           double* smear, const std::vector<std::vector<int>>* balls, const double* centre) {
  const int m = static_cast<int>(J.size());
  TopPair t;
  if (!top_pair_terms(A0, t)) return std::numeric_limits<double>::infinity();
  const VecNT<Interval>&U = t.U, &V = t.V;
  const Interval nu2 = t.nu2;
  // a: x^T H x <= x^T H0 x + sum_k r_k |x^T F_k x| (the exact maximum of a linear function
  // over the box); g: ||(I - x x^T) H x|| <= ||(I - x x^T) H0 x|| + sum_k r_k ||(I - x x^T) F_k x||;
  // d: z^T H z over unit z orthogonal to x, d0 + sum_k r_k ||J_k||_F.
  Interval a = t.q0, g = t.p0, d = t.d0;
  std::vector<double> gk(m, 0.0);
  std::vector<char> in_ball(m, 0);
  if (balls && centre)
    for (const auto& b : *balls)
      for (int k : b) in_ball[k] = 1;
  std::vector<Interval> q(m, Interval(0.0));
  for (int k = 0; k < m; ++k) {
    sign[k] = 1.0;
    if (!(r[k] > 0) && !in_ball[k]) continue;
    Interval qk, pk;
    dilation_terms(J[k], U, V, nu2, qk, pk);
    q[k] = qk;
    if (!(r[k] > 0)) continue;
    const Interval rk(r[k]);
    if (!in_ball[k]) a += Interval(qk.mag()) * rk;
    g += pk * rk;
    d += frobenius(J[k]) * rk;
    sign[k] = qk.mid() >= 0 ? 1.0 : -1.0;
    gk[k] = (pk * rk).hi;
  }
  if (balls && centre)
    for (const auto& b : *balls) {
      Interval boxed(0.0), shift(0.0), norm2(0.0);
      for (int k : b) {
        boxed += Interval(q[k].mag()) * Interval(r[k]);
        shift -= Interval(centre[k]) * q[k];
        norm2 += sqr(Interval(q[k].mag()));
      }
      const Interval ball = shift + sqrt(norm2);
      a += Interval(std::min(boxed.hi, ball.hi));
    }
  // The largest eigenvalue of [[a, g], [g, d]] bounds y^T H y over unit y = alpha x + beta z
  // (it is increasing in a, d and g >= 0).
  const Interval half_sum = (Interval(a.hi) + Interval(d.hi)) / Interval(2.0);
  const Interval half_diff = (Interval(a.hi) - Interval(d.hi)) / Interval(2.0);
  const Interval phi = half_sum + sqrt(sqr(half_diff) + sqr(Interval(g.hi)));
  // How much each coordinate's share of g lifts the bound above a (the part that splitting
  // that coordinate removes): d phi / d g * g_k.
  const double slope = g.hi / std::max(std::sqrt(half_diff.mag() * half_diff.mag() + g.hi * g.hi), 1e-300);
  for (int k = 0; k < m; ++k) smear[k] = slope * gk[k];
  return phi.hi;
}

void matrix_norm_monotone(const MatN& A0, const std::vector<MatN>& J, const std::vector<MatN>& RG,
                          const double* r, const MatN& Rm, int* dir) {
  const int m = static_cast<int>(J.size());
  for (int k = 0; k < m; ++k) dir[k] = 0;
  TopPair t;
  if (!top_pair_terms(A0, t)) return;
  const VecNT<Interval>&U = t.U, &V = t.V;
  const Interval nu2 = t.nu2;
  // For every z of the box, with H(z) = dil(dD(z)) and x = (U; V)/nu:
  //   a(z) = x^T H(z) x >= a_lo = x^T H0 x - sum_k r_k |x^T F_k x| - ||rho||,
  //   ||(I - x x^T) H(z) x|| <= g,  w^T H(z) w <= d (w unit, orthogonal to x),
  // the same terms as matrix_affine_upper's, with the remainder's ||rho||_2 <= ||Rm||_2 added.
  const Interval rho(spectral_upper(Rm));
  Interval a_lo = t.q0 - rho, g = t.p0 + rho, d = t.d0 + rho;
  std::vector<Interval> qk(m), pk(m), fk(m);
  for (int k = 0; k < m; ++k) {
    if (!(r[k] > 0)) continue;
    dilation_terms(J[k], U, V, nu2, qk[k], pk[k]);
    fk[k] = frobenius(J[k]);
    const Interval rk(r[k]);
    a_lo -= Interval(qk[k].mag()) * rk;
    g += pk[k] * rk;
    d += fk[k] * rk;
  }
  // A top unit eigenvector y = alpha x + beta w of H(z): lambda_max = y^T H y >= a(z), and
  // y^T H y <= alpha^2 a(z) + 2 |alpha beta| g + beta^2 d, so beta^2 a(z) <= 2 |alpha beta| g + beta^2 d,
  // i.e. |beta| / |alpha| <= 2 g / (a(z) - d) <= 2 g / (a_lo - d) =: tan_max when a_lo > d.
  const Interval gap = a_lo - d;
  if (!(gap.lo > 0)) return;
  const Interval tan_max = Interval(2.0) * Interval(g.hi) / Interval(gap.lo);
  const Interval s2 = Interval((sqr(tan_max) / (Interval(1.0) + sqr(tan_max))).hi);  // sin^2 theta, rounded up
  const Interval s = sqrt(s2);
  for (int k = 0; k < m; ++k) {
    // y^T F y = alpha^2 x^T F x + 2 alpha beta w^T F x + beta^2 w^T F w for every F of the
    // gradient's enclosure, F = dil(J_k + Delta), |Delta| <= RG_k: x^T F x in q_k +- ||Delta||,
    // ||(I - x x^T) F x|| <= p_k + ||Delta||, ||F|| <= ||J_k||_F + ||Delta||; and alpha^2 >= 1 - s^2.
    if (!(r[k] > 0)) continue;  // a point in z_k already
    const Interval rg = frobenius(RG[k]);
    const Interval P = Interval(pk[k].hi) + rg, Phi = Interval(fk[k].hi) + rg;
    const Interval lo = Interval(qk[k].lo) - rg, hi = Interval(qk[k].hi) + rg;
    const Interval off = Interval(2.0) * s * P + s2 * Phi;
    if (lo.lo > 0 && ((Interval(1.0) - s2) * Interval(lo.lo) - off).lo > 0) dir[k] = 1;
    else if (hi.hi < 0 && ((Interval(1.0) - s2) * Interval(hi.hi) + off).hi < 0) dir[k] = -1;
  }
}

MatNT<Interval> quadratic_pattern_matrix(const std::vector<MatNT<Interval>>& N, const double* u) {
  const int n = N.empty() ? 0 : static_cast<int>(N[0].rows());
  MatNT<Interval> P(n, n);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < n; ++k) {
      Interval pjk(0.0);
      for (size_t e = 0; e < N.size(); ++e) pjk -= Interval(u[e]) * N[e](j, k);
      P(j, k) = pjk;
    }
  return P;
}

Interval quadratic_pattern_upper(const std::vector<MatNT<Interval>>& N, const double* u) {
  return quadratic_pattern_upper(quadratic_pattern_matrix(N, u));
}

Interval quadratic_pattern_upper(const MatNT<Interval>& P) {
  const int n = static_cast<int>(P.rows());
  Interval qb(0.0);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < n; ++k) qb += j == k ? Interval(std::max(0.0, P(j, k).hi)) : Interval(P(j, k).mag());
  // Up to 4 joints also the vertices: with P's negative diagonal entries raised to 0 (an upper
  // bound, z_j^2 >= 0) z^T P' z is convex in each z_j alone, so its maximum over the box is at a
  // vertex v in {-1, 1}^n, where it is sum_j max(0, P_jj) + sum_{j != k} v_j v_k P_jk: at most the
  // bound above, equal to it only when every off-diagonal sign can be matched at once.
  if (n > 4) return Interval(qb.hi);
  double best = -std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << n); ++mask) {
    Interval acc(0.0);
    for (int j = 0; j < n; ++j) {
      acc += Interval(std::max(0.0, P(j, j).hi));
      const bool sj = mask >> j & 1;
      for (int k = 0; k < n; ++k)
        if (k != j) acc += Interval((sj == static_cast<bool>(mask >> k & 1)) ? P(j, k).hi : -P(j, k).lo);
    }
    best = std::max(best, acc.hi);
  }
  return Interval(std::min(qb.hi, best));
}

Interval quadratic_face_upper(const MatNT<Interval>& P, const Interval* slope) {
  const int n = static_cast<int>(P.rows());
  double tau[kMaxDof];
  for (int a = 0; a < n; ++a) {
    Interval pm(0.0);
    for (int b = 0; b < n; ++b) pm += Interval(P(a, b).mag());
    pm = pm * Interval(2.0);
    tau[a] = (slope[a] - pm).lo > 0 ? 1.0 : (slope[a] + pm).hi < 0 ? -1.0 : 0.0;
  }
  Interval q(0.0);
  for (int a = 0; a < n; ++a) {
    if (tau[a] != 0.0) {  // the fixed block, exactly
      for (int b = 0; b < n; ++b)
        if (tau[b] != 0.0) q += Interval(tau[a] * tau[b]) * P(a, b);
    } else {  // a free row: its products with the fixed ones, its own square, the other free ones
      Interval cross(0.0);
      for (int b = 0; b < n; ++b)
        if (tau[b] != 0.0) cross += Interval(tau[b]) * P(a, b);
      q += Interval(2.0) * Interval(cross.mag()) + Interval(std::max(0.0, P(a, a).hi));
      for (int b = 0; b < n; ++b)
        if (b != a && tau[b] == 0.0) q += Interval(P(a, b).mag());
    }
  }
  return Interval(q.hi);
}

double linear_quadratic_box_upper(const Interval* g, const MatNT<Interval>& P, double quadratic, int cells) {
  const int n = static_cast<int>(P.rows());
  const Interval S(static_cast<double>(cells));
  const Interval rho = Interval(1.0) / S;
  const Interval q2 = sqr(rho) * Interval(quadratic);
  int count = 1;
  for (int a = 0; a < n; ++a) count *= cells;
  double best = -std::numeric_limits<double>::infinity();
  Interval c[kMaxDof];
  for (int cell = 0; cell < count; ++cell) {
    for (int a = 0, rest = cell; a < n; ++a, rest /= cells)
      c[a] = (Interval(static_cast<double>(2 * (rest % cells) + 1)) - S) / S;
    Interval f = q2;
    for (int a = 0; a < n; ++a) {
      Interval grad = g[a];
      for (int k = 0; k < n; ++k) {
        const Interval pc = P(a, k) * c[k];
        f += c[a] * pc;
        grad += Interval(2.0) * pc;
      }
      f += c[a] * g[a] + Interval(grad.mag()) * rho;
    }
    best = std::max(best, f.hi);
  }
  return best;
}

}  // namespace cdcsynth
