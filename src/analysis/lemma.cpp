// Lemma constants (7)-(9), (17)-(19) and the refinements of notes.md. See docs/analysis.md
// for the derivations, in particular the tail argument of the supremum in (8).
#include "cdcsynth/analysis/lemma.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <queue>
#include <unsupported/Eigen/MatrixFunctions>

#include "matrix2.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"

namespace cdcsynth {
namespace {

constexpr double kLn10 = 2.302585092994046;

// sup_{t>=0} f(t), f(t) = ||e^{At}|| e^{kappa t}, for any A whose norm_exp(t) = ||e^{At}||.
// Tail: f is submultiplicative up to the factor e^{kappa t}, f(a+b) <= f(a) f(b). Once some
// tau has f(tau) < 1, every t = m tau + r (0 <= r < tau) has f(t) <= f(tau)^m f(r) <= f(r),
// so the supremum over [0, inf) equals the maximum over [0, tau].
// On [0, tau], branch and bound: with nu_+ = lambda_max((A+A')/2) and nu_- = -lambda_min,
// f(t_k + d) <= f(t_k) e^{(nu_+ + kappa) d} and f(t_{k+1} - d) ... <= f(t_{k+1}) e^{(nu_- - kappa) d},
// so every cell has a certified upper bound; cells are bisected until no bound exceeds the
// best value found by more than the relative tolerance. Returns the certified upper bound.
template <class NormExp>
double certified_supremum(NormExp norm_exp, double nu_plus, double nu_minus, double kappa,
                          double time_scale, double* best_value, double* best_t,
                          bool certify = true) {
  auto f = [&](double t) { return norm_exp(t) * std::exp(kappa * t); };
  // The tail search compares log f with 0: for large t, e^{kappa t} overflows and
  // ||e^{At}|| underflows, and their product would be 0 * inf = NaN.
  auto log_f = [&](double t) { return std::log(norm_exp(t)) + kappa * t; };
  double tau = time_scale;
  while (!(log_f(tau) < 0.0)) {
    tau *= 2.0;
    if (tau > 1e9 * time_scale)
      throw NumericalError("g(kappa) of (8): ||e^{At}|| e^{kappa t} does not decay; is A Hurwitz?");
  }
  const double a = nu_plus + kappa, b = nu_minus - kappa;
  struct Cell {
    double t0, t1, f0, f1, bound;
    bool operator<(const Cell& o) const { return bound < o.bound; }
  };
  auto bound_of = [&](double t0, double t1, double f0, double f1) {
    const double h = t1 - t0;
    if (a + b <= 0) return std::min(f0 * std::exp(std::max(a, 0.0) * h), f1 * std::exp(std::max(b, 0.0) * h));
    // The two exponential envelopes cross at d*; their minimum peaks there.
    double d = (std::log(f1 / f0) + b * h) / (a + b);
    d = std::clamp(d, 0.0, h);
    return std::max(f0, std::min(f0 * std::exp(a * d), f1 * std::exp(b * (h - d))));
  };
  const int cells = 512;
  std::priority_queue<Cell> queue;
  double best = 1.0, tbest = 0.0;  // f(0) = 1
  double prev_t = 0.0, prev_f = 1.0;
  for (int k = 1; k <= cells; ++k) {
    const double t = tau * k / cells, ft = f(t);
    if (ft > best) best = ft, tbest = t;
    queue.push({prev_t, t, prev_f, ft, bound_of(prev_t, t, prev_f, ft)});
    prev_t = t, prev_f = ft;
  }
  // Polish the best grid point by golden section first, so that the bisection only has to
  // certify (cells near the maximum need width ~ 2 tol / a).
  {
    double lo = std::max(0.0, tbest - tau / cells), hi = std::min(tau, tbest + tau / cells);
    const double phi = 0.5 * (std::sqrt(5.0) - 1);
    for (int k = 0; k < 60; ++k) {
      const double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
      if (f(x1) > f(x2)) hi = x2; else lo = x1;
    }
    const double tm = 0.5 * (lo + hi), fm = f(tm);
    if (fm > best) best = fm, tbest = tm;
  }
  if (!certify) {  // the estimate used while searching kappa: grid + polish only
    if (best_value) *best_value = best;
    if (best_t) *best_t = tbest;
    return best;
  }
  const double tolerance = 1e-6;
  for (int iter = 0; iter < 400000 && queue.top().bound > best * (1 + tolerance); ++iter) {
    const Cell c = queue.top();
    queue.pop();
    const double tm = 0.5 * (c.t0 + c.t1), fm = f(tm);
    if (fm > best) best = fm, tbest = tm;
    queue.push({c.t0, tm, c.f0, fm, bound_of(c.t0, tm, c.f0, fm)});
    queue.push({tm, c.t1, fm, c.f1, bound_of(tm, c.t1, fm, c.f1)});
  }
  if (best_value) *best_value = best;
  if (best_t) *best_t = tbest;
  return std::max(best, queue.top().bound);
}

double spectral_norm(const MatX& m) {
  return Eigen::JacobiSVD<MatX>(m).singularValues()(0);
}

// The distinct 2x2 blocks of A (7) for diagonal gains: joint i has [[0,1],[-kp_i,-kv_i]].
Matrix2 joint_block(double kv, double kp) { return Matrix2{0.0, 1.0, -kp, -kv}; }

// sup_t ||e^{A_i t}|| e^{kappa t} for one 2x2 block (closed-form exponential).
double block_growth(const Matrix2& block, double kappa, double* attained, double* t_at,
                    bool certify = true) {
  const Eigen::Matrix2d m = block.eigen();
  const Eigen::Matrix2d sym = 0.5 * (m + m.transpose());
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(sym).eigenvalues();
  const double scale = 1.0 / std::max(block.spectral_norm(), 1e-12);
  return certified_supremum([&](double t) { return block.exp(t).spectral_norm(); }, ev(1), -ev(0),
                            kappa, scale, attained, t_at, certify);
}

struct Growth {
  double g, attained, t;
};

Growth gains_growth(const VecN& kv, const VecN& kp, double kappa, bool certify = true) {
  Growth out{0, 0, 0};
  for (int i = 0; i < kv.size(); ++i) {
    bool seen = false;
    for (int j = 0; j < i; ++j) seen = seen || (kv[j] == kv[i] && kp[j] == kp[i]);
    if (seen) continue;
    double att = 0, t = 0;
    const double g = block_growth(joint_block(kv[i], kp[i]), kappa, &att, &t, certify);
    if (g > out.g) out.g = g;
    if (att > out.attained) out.attained = att, out.t = t;
  }
  return out;
}

double decay_rate_of(const VecN& kv, const VecN& kp) {
  double rate = INFINITY;
  for (int i = 0; i < kv.size(); ++i) {
    // Roots of s^2 + kv s + kp: the slower one decides.
    const double disc = kv[i] * kv[i] - 4 * kp[i];
    const double r = disc >= 0 ? 0.5 * (kv[i] - std::sqrt(disc)) : 0.5 * kv[i];
    rate = std::min(rate, r);
  }
  return rate;
}

// The L1 norms of the impulse responses of e and e' to s, per joint and for the 2-norm
// (max over joints inside the integral). xi' = A xi + B s, e = [0 I] xi, e' = [0 I] A xi + s.
// Exact propagation by e^{A dt}, trapezoidal rule on |h|, plus a certified tail bound
// ||C|| g(k) e^{-k T}/k with k = decay/2.
void impulse_norms(LemmaConstants& L) {
  const int n = static_cast<int>(L.kv.size());
  double omega = 0, tail_time = 0;
  std::vector<Matrix2> step(n), phi(n, Matrix2{1, 0, 0, 1}), blocks(n);
  std::vector<double> tail_e(n), tail_edot(n), tail_rate(n);
  const double target = 1e-10;
  for (int i = 0; i < n; ++i) {
    blocks[i] = joint_block(L.kv[i], L.kp[i]);
    omega = std::max(omega, blocks[i].spectral_norm());
    const double k = 0.5 * decay_rate_of(L.kv.segment(i, 1), L.kp.segment(i, 1));
    const double g = block_growth(blocks[i], k, nullptr, nullptr);
    const double c_edot = std::hypot(L.kp[i], L.kv[i]);  // ||[0 1] A_i||
    // Integration ends where the tail of the larger response is below target.
    tail_time = std::max(tail_time, std::log(std::max(1.0, c_edot) * g / (k * target)) / k);
    tail_e[i] = g / k, tail_edot[i] = c_edot * g / k, tail_rate[i] = k;  // times e^{-k T}
  }
  // About 2000 steps per radian of the fastest mode: the trapezoidal error stays near 1e-7.
  const double dt = 1.0 / (2000.0 * omega);
  const long steps = checked_count(tail_time / dt, limits::kMaxLemmaSteps, "gains",
                                   "the lemma integral's step count (K_v, K_p too far apart)", 'c');
  for (int i = 0; i < n; ++i) step[i] = blocks[i].exp(dt);
  VecN ie = VecN::Zero(n), iedot = VecN::Zero(n), ijoint = VecN::Zero(n);
  double i_tight = 0, i_e = 0, i_edot = 0;
  auto sample = [&](double w, const std::vector<Matrix2>& P) {
    double m_tight = 0, m_e = 0, m_edot = 0;
    for (int i = 0; i < n; ++i) {
      const double he = P[i].d;                                  // (e^{A tau})_22
      const double hedot = -L.kp[i] * P[i].b - L.kv[i] * P[i].d;  // (A e^{A tau})_22
      ie[i] += w * std::fabs(he);
      iedot[i] += w * std::fabs(hedot);
      ijoint[i] += w * std::max(std::fabs(he), std::fabs(hedot));
      m_tight = std::max(m_tight, std::hypot(he, hedot));
      m_e = std::max(m_e, std::fabs(he));
      m_edot = std::max(m_edot, std::fabs(hedot));
    }
    i_tight += w * m_tight, i_e += w * m_e, i_edot += w * m_edot;
  };
  for (long k = 0; k <= steps; ++k) {
    sample((k == 0 || k == steps) ? 0.5 * dt : dt, phi);
    for (int i = 0; i < n; ++i) phi[i] = phi[i] * step[i];
  }
  const double T = steps * dt;
  double tail_max_e = 0, tail_max_edot = 0;
  for (int i = 0; i < n; ++i) {
    tail_e[i] *= std::exp(-tail_rate[i] * T), tail_edot[i] *= std::exp(-tail_rate[i] * T);
    ie[i] += tail_e[i], iedot[i] += tail_edot[i], ijoint[i] += tail_e[i] + tail_edot[i];
    tail_max_e = std::max(tail_max_e, tail_e[i]), tail_max_edot = std::max(tail_max_edot, tail_edot[i]);
  }
  L.epsilon_tight = 1 + i_tight + tail_max_e + tail_max_edot;
  L.L_e = i_e + tail_max_e;
  L.L_edot = 1 + i_edot + tail_max_edot;
  L.L_e_joint = ie;
  L.L_edot_joint = VecN::Ones(n) + iedot;
  L.epsilon_tight_joint = VecN::Ones(n) + ijoint;
  L.L_e_inf = L.L_e_joint.maxCoeff();
  L.L_edot_inf = L.L_edot_joint.maxCoeff();
  L.epsilon_tight_inf = L.epsilon_tight_joint.maxCoeff();
}

}  // namespace

MatX state_matrix(const VecN& kv, const VecN& kp) {
  const int n = static_cast<int>(kv.size());
  MatX A = MatX::Zero(2 * n, 2 * n);  // (7)
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -kp.asDiagonal().toDenseMatrix();
  A.bottomRightCorner(n, n) = -kv.asDiagonal().toDenseMatrix();
  return A;
}

double growth_constant(const MatX& A, double kappa, double* t_at) {
  const MatX sym = 0.5 * (A + A.transpose());
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<MatX>(sym).eigenvalues();
  const double scale = 1.0 / std::max(spectral_norm(A), 1e-12);
  return certified_supremum([&](double t) { return spectral_norm(MatX((A * t).exp())); },
                            ev(ev.size() - 1), -ev(0), kappa, scale, nullptr, t_at);
}

double log10_epsilon(double norm_A, double kappa, double g) {
  const double mu = norm_A / kappa;  // (18)
  // (17): epsilon = 2 (1 + mu) {mu / (g (1 + mu))}^{-mu}, in logarithms.
  const double ln_eps = std::log(2.0) + std::log1p(mu) - mu * (std::log(mu) - std::log(g) - std::log1p(mu));
  return ln_eps / kLn10;
}

LemmaConstants compute_lemma(const VecN& kv, const VecN& kp, std::optional<double> kappa) {
  if (kv.size() != kp.size() || kv.size() < 1)
    throw InputError("gains", "K_v and K_p need one entry per joint");
  for (int i = 0; i < kv.size(); ++i)
    if (!(kv[i] > 0 && kp[i] > 0) || !std::isfinite(kv[i]) || !std::isfinite(kp[i]))
      throw InputError("gains", "A of (7) is not Hurwitz: joint " + std::to_string(i + 1) +
                                    " has kv = " + std::to_string(kv[i]) + ", kp = " +
                                    std::to_string(kp[i]) +
                                    "; s^2 + kv s + kp is stable only when kv > 0 and kp > 0");
  LemmaConstants L;
  L.kv = kv, L.kp = kp;
  L.A = state_matrix(kv, kp);
  L.norm_A = spectral_norm(L.A);  // (9)
  L.decay_rate = decay_rate_of(kv, kp);
  // While searching kappa, g is the polished grid maximum (within ~1e-9 of the certified
  // value); the chosen kappa's g is then certified.
  auto objective = [&](double k) {
    return log10_epsilon(L.norm_A, k, gains_growth(kv, kp, k, false).g);
  };
  if (kappa) {
    if (!(*kappa > 0 && *kappa < L.decay_rate))
      throw InputError("kappa", "must lie in (0, " + std::to_string(L.decay_rate) +
                                    ") 1/s, the decay rate of A; got " + std::to_string(*kappa));
    L.kappa = *kappa;
    L.kappa_chosen = false;
  } else {
    // Coarse scan of (0, decay) then golden section on the best bracket: log epsilon is
    // smooth in kappa and tends to +inf at both ends (mu -> inf; g -> inf).
    const int m = 48;
    double best = INFINITY;
    int jbest = 1;
    for (int j = 1; j < m; ++j) {
      const double v = objective(L.decay_rate * j / m);
      if (v < best) best = v, jbest = j;
    }
    double lo = L.decay_rate * (jbest - 1) / m, hi = L.decay_rate * (jbest + 1) / m;
    lo = std::max(lo, L.decay_rate * 1e-3 / m), hi = std::min(hi, L.decay_rate * (1 - 1e-3 / m));
    const double phi = 0.5 * (std::sqrt(5.0) - 1);
    double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
    double f1 = objective(x1), f2 = objective(x2);
    while (hi - lo > 1e-5 * L.decay_rate) {
      if (f1 < f2) hi = x2, x2 = x1, f2 = f1, x1 = hi - phi * (hi - lo), f1 = objective(x1);
      else lo = x1, x1 = x2, f1 = f2, x2 = lo + phi * (hi - lo), f2 = objective(x2);
    }
    L.kappa = f1 < f2 ? x1 : x2;
  }
  const Growth gr = gains_growth(kv, kp, L.kappa);
  L.g = gr.g, L.g_attained = gr.attained, L.t_g = gr.t;
  L.mu = L.norm_A / L.kappa;                  // (18)
  L.alpha_star = L.mu / (1 + L.mu);           // corrected alpha* (notes.md)
  L.T = std::log(L.g / L.alpha_star) / L.kappa;  // (19)
  L.log10_epsilon = log10_epsilon(L.norm_A, L.kappa, L.g);  // (17)
  impulse_norms(L);
  return L;
}

const char* to_string(LemmaVariant v) {
  switch (v) {
    case LemmaVariant::Paper: return "paper";
    case LemmaVariant::Tight: return "tight";
    case LemmaVariant::Split: return "split";
  }
  return "?";
}

LemmaVariant parse_variant(const std::string& text) {
  if (text == "paper") return LemmaVariant::Paper;
  if (text == "tight") return LemmaVariant::Tight;
  if (text == "split") return LemmaVariant::Split;
  throw InputError("--lemma", "'" + text + "' is not a lemma variant; use paper, tight, split or all");
}

Neighbourhood neighbourhood(const LemmaConstants& L, LemmaVariant variant, bool infinity_norm,
                            double gamma) {
  Neighbourhood nb;
  nb.variant = variant;
  nb.infinity_norm = infinity_norm;
  const int n = static_cast<int>(L.kv.size());
  const double eps = std::pow(10.0, L.log10_epsilon);
  switch (variant) {
    case LemmaVariant::Paper:
      nb.joint_ball = true;
      nb.radius_state = eps * gamma;
      nb.box_e = nb.box_edot = VecN::Constant(n, eps * gamma);
      break;
    case LemmaVariant::Tight:
      nb.joint_ball = true;
      nb.radius_state = L.epsilon_tight * gamma;
      nb.box_e = nb.box_edot = L.epsilon_tight_joint * gamma;
      break;
    case LemmaVariant::Split:
      nb.radius_e = L.L_e * gamma;
      nb.radius_edot = L.L_edot * gamma;
      nb.box_e = L.L_e_joint * gamma;
      nb.box_edot = L.L_edot_joint * gamma;
      break;
  }
  return nb;
}

double Neighbourhood::ratio(const VecN& e, const VecN& edot) const {
  if (infinity_norm) {
    double r = 0;
    for (int i = 0; i < e.size(); ++i)
      r = std::max({r, std::fabs(e[i]) / box_e[i], std::fabs(edot[i]) / box_edot[i]});
    return r;
  }
  if (joint_ball) return std::sqrt(e.squaredNorm() + edot.squaredNorm()) / radius_state;
  return std::max(e.norm() / radius_e, edot.norm() / radius_edot);
}

bool Neighbourhood::contains(const VecN& e, const VecN& edot) const { return ratio(e, edot) <= 1.0; }

}  // namespace cdcsynth
