// Lemma constants (7)-(9), (17)-(19) and the refinements of notes.md. See docs/analysis.md
// for the derivations, in particular the tail argument of the supremum in (8).
#include "cdcsynth/analysis/lemma.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <mutex>
#include <queue>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "lemma_cache.hpp"
#include "lemma_exp.hpp"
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
// (max over joints inside the integral), as proven upper bounds (docs/analysis.md, "Lemma
// integrals"). xi' = A xi + B s, e = [0 I] xi, e' = [0 I] A xi + s; for joint block A_i the
// responses are h_j(tau) = r_j e^{A_i tau} [0; 1] with rows r_j = [0 1] A_i^j (h_0 = h_e,
// h_1 = h_e'). On each step [t_k, t_k + dt] an integrand f with Lipschitz bound L there
// lies under the tent min(f_k + L (tau - t_k), f_{k+1} + L (t_{k+1} - tau)), whose area
// is the step's bound; L comes from the derivatives at both ends plus dt/2 times a bound
// of the next derivative, down to |h_4| <= ||r_4|| g e^{-kappa t_k}, so the excess over
// the trapezoidal rule is of second order in dt. The computed e^{A t_k} carries a proven
// error bound (the step is enclosed, every product's rounding bounded), and the tail after
// T is bounded by ||r_j|| g e^{-kappa T} / kappa.
namespace lemma_integrals {

constexpr double kU = 0x1p-53;                                  // unit roundoff
constexpr double kGamma2 = 2 * kU / (1 - 2 * kU);               // a 2-term dot product's
inline double up(double x) { return x * (1 + 0x1p-40); }        // covers a few roundings
inline double down(double x) { return x * (1 - 0x1p-40); }

struct Block {
  Matrix2 A, S;        // the joint block and the midpoint of e^{A dt}
  double eta = 0;      // >= ||S - e^{A dt}|| + gamma_2 ||S||_F: what each step adds
  double g = 0, kappa = 0, rho = 0;  // sup ||e^{At}|| e^{kappa t} (certified); >= e^{-kappa dt}
  double row[5][2] = {}, rnorm[5] = {};  // r_j = [0 1] A^j (computed) and >= ||r_j||
  double row_err[5] = {};                // >= ||computed r_j - exact r_j||
  Matrix2 P{1, 0, 0, 1};  // the computed e^{A t_k}
  double conv = 0;     // sum_{j<k} ||P_j||_F rho^{k-1-j}: ||P - e^{A t_k}|| <= g eta conv
  double decay = 1;    // >= e^{-kappa t_k}
};

// Upper and lower bounds of |h_j(t_k)|, j = 0..3.
struct Sample {
  double hi[4], lo[4];
};

Sample sample(const Block& b, double conv_factor) {
  const double err = up(b.g * b.eta * b.conv * conv_factor);
  Sample s{};
  const double col = up(std::sqrt(b.P.b * b.P.b + b.P.d * b.P.d));  // ||the column [0; 1] of P||
  for (int j = 0; j < 4; ++j) {
    const double x = b.row[j][0] * b.P.b, y = b.row[j][1] * b.P.d, h = std::fabs(x + y);
    const double e = up(b.rnorm[j] * err + b.row_err[j] * col + kGamma2 * (std::fabs(x) + std::fabs(y)));
    s.hi[j] = up(h + e);
    s.lo[j] = std::max(0.0, down(h - e));
  }
  return s;
}

// Area of the tent min(f0 + L x, f1 + L (dt - x)) over [0, dt], and its peak.
double tent_area(double f0, double f1, double L, double dt) {
  if (!(L > 0)) return dt * std::max(f0, f1);
  const double x = (f1 - f0 + L * dt) / (2 * L);
  if (x <= 0) return f1 * dt + 0.5 * L * dt * dt;
  if (x >= dt) return f0 * dt + 0.5 * L * dt * dt;
  return f0 * x + 0.5 * L * x * x + f1 * (dt - x) + 0.5 * L * (dt - x) * (dt - x);
}
double tent_peak(double f0, double f1, double L, double dt) {
  const double x = L > 0 ? std::clamp((f1 - f0 + L * dt) / (2 * L), 0.0, dt) : 0.0;
  return std::min(f0 + L * x, f1 + L * (dt - x));
}
// The least value of max(l0 - L x, l1 - L (dt - x)) on [0, dt], at least 0.
double valley(double l0, double l1, double L, double dt) {
  const double x = L > 0 ? std::clamp((l0 - l1 + L * dt) / (2 * L), 0.0, dt) : 0.0;
  return std::max(0.0, std::max(l0 - L * x, l1 - L * (dt - x)));
}

// The four integrands of one block on one step: 0 |h_e|, 1 |h_e'|, 2 ||(h_e, h_e')||,
// 3 max(|h_e|, |h_e'|); their end values (upper, lower) and Lipschitz bounds.
struct Step {
  double f0[4], f1[4], l0[4], l1[4], L[4];
};

Step step_bounds(const Block& b, const Sample& s0, const Sample& s1, double dt) {
  const double d4 = up(b.rnorm[4] * b.g * b.decay);  // >= |h_4| on the step
  const double sup3 = up(std::max(s0.hi[3], s1.hi[3]) + 0.5 * dt * d4);
  const double sup2 = up(std::max(s0.hi[2], s1.hi[2]) + 0.5 * dt * sup3);
  const double sup1 = up(std::max(s0.hi[1], s1.hi[1]) + 0.5 * dt * sup2);
  Step st{};
  const Sample* ends[2] = {&s0, &s1};
  double* hi[2] = {st.f0, st.f1};
  double* lo[2] = {st.l0, st.l1};
  for (int e = 0; e < 2; ++e) {
    const Sample& x = *ends[e];
    hi[e][0] = x.hi[0], hi[e][1] = x.hi[1], hi[e][2] = up(std::sqrt(x.hi[0] * x.hi[0] + x.hi[1] * x.hi[1]));
    hi[e][3] = std::max(x.hi[0], x.hi[1]);
    lo[e][0] = x.lo[0], lo[e][1] = x.lo[1], lo[e][2] = down(std::sqrt(x.lo[0] * x.lo[0] + x.lo[1] * x.lo[1]));
    lo[e][3] = std::max(x.lo[0], x.lo[1]);
  }
  st.L[0] = sup1, st.L[1] = sup2, st.L[2] = up(std::sqrt(sup1 * sup1 + sup2 * sup2)), st.L[3] = std::max(sup1, sup2);
  return st;
}

}  // namespace lemma_integrals

void impulse_norms(LemmaConstants& L, double steps_per_radian = 2000) {
  using namespace lemma_integrals;
  const int n = static_cast<int>(L.kv.size());
  // One integration per distinct block (joints with equal gains share it).
  std::vector<Block> blocks;
  std::vector<int> block_of(n);
  double omega = 0, tail_time = 0;
  const double target = 1e-10;
  for (int i = 0; i < n; ++i) {
    int found = -1;
    for (int j = 0; j < i; ++j)
      if (L.kv[j] == L.kv[i] && L.kp[j] == L.kp[i]) found = block_of[j];
    if (found >= 0) {
      block_of[i] = found;
      continue;
    }
    block_of[i] = static_cast<int>(blocks.size());
    Block b;
    b.A = joint_block(L.kv[i], L.kp[i]);
    b.kappa = 0.5 * decay_rate_of(L.kv.segment(i, 1), L.kp.segment(i, 1));
    b.g = block_growth(b.A, b.kappa, nullptr, nullptr);
    double r[2] = {0.0, 1.0};
    const double fro = up(std::sqrt(b.A.b * b.A.b + b.A.c * b.A.c + b.A.d * b.A.d));  // ||A||_F (a = 0)
    for (int j = 0; j < 5; ++j) {
      b.row[j][0] = r[0], b.row[j][1] = r[1];
      // r_0 = [0 1] and r_1 = [-kp, -kv] are exact; each later product rounds by at most
      // gamma_2 |r_{j-1}| |A| entrywise, so the error is at most j gamma_2 ||A||_F^j.
      b.row_err[j] = j < 2 ? 0.0 : up(j * kGamma2 * std::pow(fro, j) * (1 + 1e-12));
      b.rnorm[j] = up(std::hypot(r[0], r[1]) + b.row_err[j]);
      const double r0 = r[0] * b.A.a + r[1] * b.A.c, r1 = r[0] * b.A.b + r[1] * b.A.d;  // r A
      r[0] = r0, r[1] = r1;
    }
    omega = std::max(omega, b.A.spectral_norm());
    // Integration ends where the tail of the larger response is below target.
    tail_time = std::max(tail_time, std::log(std::max(1.0, b.rnorm[1]) * b.g / (b.kappa * target)) / b.kappa);
    blocks.push_back(b);
  }
  // About 2000 steps per radian of the fastest mode still integrated: the bound's excess
  // over the integral stays near 1e-7 (second order in dt). A block whose tail from now on
  // is below target leaves the integration (its tail is added), and the step then grows to
  // the remaining blocks' own: joints with very different gains cost the fast one's
  // settling time at its step, not the slow one's.
  const long steps = checked_count(tail_time * steps_per_radian * omega, limits::kMaxLemmaSteps, "gains",
                                   "the lemma integral's step count (K_v, K_p too far apart)", 'c');
  // A sum of m non-negative terms computed in double is within (m + 1) u of the exact sum;
  // m is at most `allowed` (checked below; the margin covers the inflated decay bound).
  const long allowed = steps + steps / 100 + 1000;
  const double sum_factor = 1 + 4 * kU * (static_cast<double>(allowed) + 100);
  const size_t nb = blocks.size();
  std::vector<std::array<double, 4>> integral(nb, {0, 0, 0, 0});  // per block, the 4 integrands
  double two_norm[3] = {0, 0, 0};  // of the max over blocks: e, e', (e, e')
  std::vector<double> tail_e(nb), tail_edot(nb);
  std::vector<size_t> alive(nb);
  for (size_t i = 0; i < nb; ++i) alive[i] = i;
  std::vector<Sample> prev(nb), cur(nb);
  std::vector<Step> cell(nb);
  for (size_t i = 0; i < nb; ++i) prev[i] = sample(blocks[i], sum_factor);
  long done = 0;
  double dt = 0;
  auto set_step = [&] {
    double w = 0;
    for (size_t i : alive) w = std::max(w, blocks[i].A.spectral_norm());
    dt = 1.0 / (steps_per_radian * w);
    for (size_t i : alive) {
      Block& b = blocks[i];
      const double rad = enclose_block_exp(b.A, dt, b.S);
      const double sf = up(std::sqrt(b.S.a * b.S.a + b.S.b * b.S.b + b.S.c * b.S.c + b.S.d * b.S.d));
      b.eta = up(rad + kGamma2 * sf);
      b.rho = up(std::exp(-b.kappa * dt));
    }
  };
  // Blocks whose tail from the current time (decay >= e^{-kappa t}) is below target leave,
  // with their tails: int_t^inf |h_j| <= ||r_j|| g e^{-kappa t} / kappa.
  auto retire = [&] {
    const size_t before = alive.size();
    alive.erase(std::remove_if(alive.begin(), alive.end(), [&](size_t i) {
                  const Block& b = blocks[i];
                  if (std::max(1.0, b.rnorm[1]) * b.g * b.decay / b.kappa >= target) return false;
                  tail_e[i] = up(b.g * b.decay / b.kappa);
                  tail_edot[i] = up(b.rnorm[1] * tail_e[i]);
                  return true;
                }),
                alive.end());
    return alive.size() != before;
  };
  retire();
  if (!alive.empty()) set_step();
  while (!alive.empty()) {
    if (++done > allowed) throw NumericalError("lemma integrals: more steps than estimated");
    for (size_t i : alive) {
      Block& b = blocks[i];
      const double pf = up(std::sqrt(b.P.a * b.P.a + b.P.b * b.P.b + b.P.c * b.P.c + b.P.d * b.P.d));
      b.P = b.P * b.S;
      b.conv = b.rho * b.conv + pf;
      cur[i] = sample(b, sum_factor);
      cell[i] = step_bounds(b, prev[i], cur[i], dt);  // b.decay still bounds e^{-kappa t_{k-1}}
      b.decay *= b.rho;
      for (int f = 0; f < 4; ++f) integral[i][f] += tent_area(cell[i].f0[f], cell[i].f1[f], cell[i].L[f], dt);
    }
    for (int f = 0; f < 3; ++f) {
      if (alive.size() == 1) {
        const Step& c = cell[alive[0]];
        two_norm[f] += tent_area(c.f0[f], c.f1[f], c.L[f], dt);
        continue;
      }
      // The max over blocks: the tent of a block that stays above every other one on the
      // step, else (the max may switch inside the step) the highest peak times dt.
      size_t top = alive[0];
      double top_low = -1, peak = 0;
      for (size_t i : alive) {
        const Step& c = cell[i];
        const double low = valley(c.l0[f], c.l1[f], c.L[f], dt);
        if (low > top_low) top_low = low, top = i;
        peak = std::max(peak, tent_peak(c.f0[f], c.f1[f], c.L[f], dt));
      }
      bool dominates = true;
      for (size_t i : alive)
        if (i != top && tent_peak(cell[i].f0[f], cell[i].f1[f], cell[i].L[f], dt) > top_low) dominates = false;
      two_norm[f] += dominates ? tent_area(cell[top].f0[f], cell[top].f1[f], cell[top].L[f], dt) : dt * peak;
    }
    for (size_t i : alive) prev[i] = cur[i];
    if (retire() && !alive.empty()) set_step();
  }
  // The max over blocks of the tails is at most their sum.
  double sum_tail_e = 0, sum_tail_edot = 0;
  for (size_t i = 0; i < nb; ++i) sum_tail_e += tail_e[i], sum_tail_edot += tail_edot[i];
  sum_tail_e = up(sum_tail_e), sum_tail_edot = up(sum_tail_edot);
  auto total = [&](double s) { return up(s * sum_factor); };
  L.epsilon_tight = up(1 + total(two_norm[2]) + sum_tail_e + sum_tail_edot);
  L.L_e = up(total(two_norm[0]) + sum_tail_e);
  L.L_edot = up(1 + total(two_norm[1]) + sum_tail_edot);
  L.L_e_joint = VecN(n), L.L_edot_joint = VecN(n), L.epsilon_tight_joint = VecN(n);
  for (int i = 0; i < n; ++i) {
    const int b = block_of[i];
    L.L_e_joint[i] = up(total(integral[b][0]) + tail_e[b]);
    L.L_edot_joint[i] = up(1 + total(integral[b][1]) + tail_edot[b]);
    L.epsilon_tight_joint[i] = up(1 + total(integral[b][3]) + tail_e[b] + tail_edot[b]);
  }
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

namespace {

LemmaConstants compute_lemma_uncached(const VecN& kv, const VecN& kp, std::optional<double> kappa) {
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

}  // namespace

// The constants are a pure function of (K_v, K_p, kappa) and take about 0.1 s for 7 joints
// (the kappa search and the impulse integrals); one analyze of a robot that fails asks for
// the same ones five times (the analysis, then the nominal check's four runs), a synthesis
// many more. The last few results are kept; only successful ones (bad gains throw again).
namespace {

struct LemmaEntry {
  VecN kv, kp;
  std::optional<double> kappa;
  LemmaConstants constants;
};
std::mutex lemma_mutex;
std::deque<LemmaEntry> lemma_recent;  // newest first

}  // namespace

void forget_lemma_results() {
  std::lock_guard<std::mutex> lock(lemma_mutex);
  lemma_recent.clear();
}

LemmaConstants compute_lemma(const VecN& kv, const VecN& kp, std::optional<double> kappa) {
  constexpr size_t kKept = 16;
  auto same = [&](const LemmaEntry& e) {  // sizes first: Eigen's == needs equal sizes
    return e.kv.size() == kv.size() && e.kp.size() == kp.size() && e.kv == kv && e.kp == kp && e.kappa == kappa;
  };
  {
    std::lock_guard<std::mutex> lock(lemma_mutex);
    for (const LemmaEntry& e : lemma_recent)
      if (same(e)) return e.constants;
  }
  LemmaConstants L = compute_lemma_uncached(kv, kp, kappa);  // outside the lock: threads compute in parallel
  std::lock_guard<std::mutex> lock(lemma_mutex);
  if (std::none_of(lemma_recent.begin(), lemma_recent.end(), same)) {
    lemma_recent.push_front({kv, kp, kappa, L});
    if (lemma_recent.size() > kKept) lemma_recent.pop_back();
  }
  return L;
}

LemmaConstants impulse_norm_bounds(const VecN& kv, const VecN& kp, double steps_per_radian) {
  if (!(steps_per_radian >= 4)) throw InputError("steps_per_radian", "must be >= 4");
  LemmaConstants L;
  L.kv = kv, L.kp = kp;
  impulse_norms(L, steps_per_radian);
  return L;
}

const std::array<LemmaVariantInfo, 3>& lemma_variants() {
  static const std::array<LemmaVariantInfo, 3> table{{
      {LemmaVariant::Paper, "paper", "Lemma 2 as published: one ball of radius epsilon gamma, epsilon of (17)", false},
      {LemmaVariant::Tight, "tight", "one ball of radius epsilon_tight gamma (notes.md)", true},
      {LemmaVariant::Split, "split", "an e-ball of radius L_e gamma times an e'-ball of radius L_edot gamma (notes.md)", true},
  }};
  return table;
}

const LemmaVariantInfo& variant_info(LemmaVariant v) {
  for (const LemmaVariantInfo& i : lemma_variants())
    if (i.variant == v) return i;
  throw std::logic_error("variant_info: a LemmaVariant without an entry in lemma_variants()");
}

const LemmaVariantInfo& variant_info(const std::string& key, const std::string& option) {
  for (const LemmaVariantInfo& i : lemma_variants())
    if (key == i.key) return i;
  std::string keys;
  for (const char* k : lemma_variant_keys()) keys += std::string(k) + ", ";
  throw InputError(option, "'" + key + "' is not a lemma variant; use " + keys.substr(0, keys.size() - 2) + " or all");
}

std::vector<const char*> lemma_variant_keys(bool rigorous_only) {
  std::vector<const char*> keys;
  for (const LemmaVariantInfo& i : lemma_variants())
    if (i.rigorous || !rigorous_only) keys.push_back(i.key);
  return keys;
}

std::vector<LemmaVariant> default_variants() {
  std::vector<LemmaVariant> all;
  for (const LemmaVariantInfo& i : lemma_variants()) all.push_back(i.variant);
  return all;
}

const char* to_string(LemmaVariant v) { return variant_info(v).key; }

LemmaVariant parse_variant(const std::string& text) { return variant_info(text).variant; }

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
