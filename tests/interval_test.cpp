// Interval arithmetic: every result encloses the exact real result. The checks are exact:
// the sign of a residual such as a*b - lo is computed by one fma, which rounds once, and
// rounding never changes a sign; so "lo <= a*b" is decided without any tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdcsynth/dynamics/first_order.hpp"
#include "cdcsynth/dynamics/interval.hpp"
#include "cdcsynth/dynamics/interval_algorithms.hpp"
#include "cdcsynth/dynamics/second_order.hpp"

namespace {

using cdcsynth::Interval;

// Exact a + b = s + e (Knuth's two-sum).
void two_sum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bb = s - a;
  e = (a - (s - bb)) + (b - bb);
}
// sign(a + b - x) exactly, for x within a few ulp of a + b (then s - x is exact).
int sign_sum_minus(double a, double b, double x) {
  double s, e;
  two_sum(a, b, s, e);
  const double d = (s - x) + e;  // s - x exact (Sterbenz), one rounding keeps the sign
  return (d > 0) - (d < 0);
}
int sign(double d) { return (d > 0) - (d < 0); }

bool encloses_sum(double lo, double hi, double a, double b) {
  return sign_sum_minus(a, b, lo) >= 0 && sign_sum_minus(a, b, hi) <= 0;
}
bool encloses_product(double lo, double hi, double a, double b) {
  return sign(std::fma(a, b, -lo)) >= 0 && sign(std::fma(a, b, -hi)) <= 0;
}
bool encloses_quotient(double lo, double hi, double a, double b) {  // b > 0
  return sign(std::fma(-lo, b, a)) >= 0 && sign(std::fma(-hi, b, a)) <= 0;
}
bool encloses_sqrt(double lo, double hi, double a) {  // lo >= 0
  return sign(std::fma(-lo, lo, a)) >= 0 && sign(std::fma(-hi, hi, a)) <= 0;
}

double random_double(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> ex(-30, 30);
  return std::ldexp(mant(rng), ex(rng));
}

TEST(Interval, OperationsEncloseTheExactResultOnRandomInputs) {
  std::mt19937_64 rng(7);
  for (int k = 0; k < 200000; ++k) {
    const double a = random_double(rng), b = random_double(rng);
    const Interval A(a), B(b);
    const Interval s = A + B, d = A - B, p = A * B;
    ASSERT_TRUE(encloses_sum(s.lo, s.hi, a, b)) << a << " + " << b;
    ASSERT_TRUE(encloses_sum(d.lo, d.hi, a, -b)) << a << " - " << b;
    ASSERT_TRUE(encloses_product(p.lo, p.hi, a, b)) << a << " * " << b;
    const double bp = std::fabs(b) + 1e-300;
    const Interval q = A / Interval(bp);
    ASSERT_TRUE(encloses_quotient(q.lo, q.hi, a, bp)) << a << " / " << bp;
    const Interval r = sqrt(Interval(std::fabs(a)));
    ASSERT_TRUE(encloses_sqrt(r.lo, r.hi, std::fabs(a))) << "sqrt " << a;
    // Outward but tight: at most a few ulp wide.
    ASSERT_LE(p.hi - p.lo, 8 * std::fabs(a * b) * 0x1p-52 + 0x1p-1070);
  }
}

TEST(Interval, EdgeInputs) {
  const double tiny = 0x1p-1074, big = 1.7976931348623157e308;
  EXPECT_LT((Interval(0.0) + Interval(0.0)).lo, 0.0);  // [-2^-1074, 2^-1074] around an exact 0
  EXPECT_TRUE(encloses_product((Interval(tiny) * Interval(0.5)).lo,
                               (Interval(tiny) * Interval(0.5)).hi, tiny, 0.5));  // underflow
  const Interval o = Interval(big) + Interval(big);  // overflow: lower end stays finite
  EXPECT_EQ(o.lo, big);
  EXPECT_TRUE(std::isinf(o.hi));
  const Interval z = Interval(1.0) / Interval(-1.0, 1.0);  // division by an interval with 0
  EXPECT_TRUE(std::isinf(z.lo) && std::isinf(z.hi));
  const Interval m = Interval(-2.0, 3.0) * Interval(-5.0, 4.0);
  EXPECT_LE(m.lo, -15.0);
  EXPECT_GE(m.hi, 12.0);
  const Interval q = sqr(Interval(-2.0, 1.0));
  EXPECT_EQ(q.lo, 0.0);
  EXPECT_GE(q.hi, 4.0);
}

// The test that fails if rounding were to nearest only: each of these results is inexact,
// so the degenerate interval [RN, RN] misses the exact value, and the checks above would
// reject it; our intervals pass them.
TEST(Interval, RoundToNearestAloneWouldFailTheseEnclosures) {
  const double third = 1.0 / 3.0, s = 0.1 + 0.2, p = 0.1 * 0.1, r = std::sqrt(2.0);
  EXPECT_FALSE(encloses_quotient(third, third, 1.0, 3.0));
  EXPECT_FALSE(encloses_sum(s, s, 0.1, 0.2));
  EXPECT_FALSE(encloses_product(p, p, 0.1, 0.1));
  EXPECT_FALSE(encloses_sqrt(r, r, 2.0));
  const Interval I3 = Interval(1.0) / Interval(3.0), Is = Interval(0.1) + Interval(0.2);
  const Interval Ip = Interval(0.1) * Interval(0.1), Ir = sqrt(Interval(2.0));
  EXPECT_TRUE(encloses_quotient(I3.lo, I3.hi, 1.0, 3.0));
  EXPECT_TRUE(encloses_sum(Is.lo, Is.hi, 0.1, 0.2));
  EXPECT_TRUE(encloses_product(Ip.lo, Ip.hi, 0.1, 0.1));
  EXPECT_TRUE(encloses_sqrt(Ir.lo, Ir.hi, 2.0));
}

// sin, cos against long double (64-bit mantissa, error far below a double's ulp) at
// points of the interval, and the extrema at k pi/2 computed in long double.
void check_trig(const Interval& x) {
  const Interval s = sin(x), c = cos(x);
  for (int j = 0; j <= 64; ++j) {
    const double t = j == 64 ? x.hi : x.lo + (x.hi - x.lo) * (j / 64.0);
    if (t < x.lo || t > x.hi) continue;
    const long double st = std::sin(static_cast<long double>(t));
    const long double ct = std::cos(static_cast<long double>(t));
    ASSERT_TRUE(s.lo <= st && st <= s.hi) << "sin " << t << " in [" << x.lo << ", " << x.hi << "]";
    ASSERT_TRUE(c.lo <= ct && ct <= c.hi) << "cos " << t;
  }
  const long double half_pi = 1.570796326794896619231321691639751442L;
  for (long m = static_cast<long>(std::floor(x.lo / 1.57)) - 2; m <= std::ceil(x.hi / 1.57) + 2; ++m) {
    const long double e = m * half_pi;
    if (e < x.lo || e > x.hi) continue;
    const long mod4 = ((m % 4) + 4) % 4;
    if (mod4 == 1) { EXPECT_EQ(s.hi, 1.0); }
    if (mod4 == 3) { EXPECT_EQ(s.lo, -1.0); }
    if (mod4 == 0) { EXPECT_EQ(c.hi, 1.0); }
    if (mod4 == 2) { EXPECT_EQ(c.lo, -1.0); }
  }
}

TEST(Interval, SinCosEncloseOnRandomAndEdgeIntervals) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> centre(-20.0, 20.0), lw(-12.0, 0.5);
  for (int k = 0; k < 20000; ++k) {
    const double c = centre(rng), w = std::pow(10.0, lw(rng));
    check_trig(Interval(c - w, c + w));
  }
  const double hp = 1.5707963267948966, pi = 3.141592653589793;
  for (double e : {0.0, hp, -hp, pi, -pi, 2 * pi, 3 * hp, 100 * pi, 1e-300})
    for (double w : {0.0, 1e-17, 1e-15, 1e-9, 0.1}) check_trig(Interval(e - w, e + w));
  check_trig(Interval(std::nextafter(hp, 2.0), 3.0));  // starts just past pi/2
  EXPECT_EQ(sin(Interval(0.0, 7.0)).lo, -1.0);
  // Tight on small intervals: no wider than the true range plus the 2 x 5 ulp of widening.
  const Interval s = sin(Interval(0.5, 0.5001));
  EXPECT_LT(s.hi - s.lo, std::sin(0.5001) - std::sin(0.5) + 1e-14);
}

TEST(Interval, FirstOrderGradientEnclosesTheDerivative) {
  using F = cdcsynth::FirstOrder<2>;
  // f(x, y) = sin(x) y / sqrt(1 + x^2) on a box; derivative by hand at points inside.
  const Interval X(0.3, 0.4), Y(-1.0, 2.0);
  const F x = F::variable(X, 0), y = F::variable(Y, 1);
  const F f = sin(x) * y / sqrt(F(1.0) + x * x);
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 12; ++j) {
      const double a = i == 10 ? 0.4 : 0.3 + 0.01 * i, b = -1.0 + 0.25 * j;
      const double r = std::sqrt(1 + a * a);
      const double fx = (std::cos(a) * r - std::sin(a) * a / r) * b / (r * r);
      const double fy = std::sin(a) / r;
      EXPECT_TRUE(f.v.contains(std::sin(a) * b / r));
      EXPECT_TRUE(f.g[0].contains(fx)) << a << " " << b;
      EXPECT_TRUE(f.g[1].contains(fy));
    }
}


TEST(Interval, SecondOrderHessianEnclosesTheSecondDerivatives) {
  using S = cdcsynth::SecondOrder<3>;
  // f(x, y) = sin(x) y / sqrt(1 + x^2) + cos(x y) / (2 + y) on a box, with a constant factor and
  // a third, unused variable (its row of the Hessian must be zero); derivatives by central
  // differences of the double function at points inside (error below 1e-6 here).
  // A small box, so that the enclosures are tight and a wrong term shows.
  const Interval X(0.3, 0.31), Y(1.0, 1.03);
  const S x = S::variable(X, 0), y = S::variable(Y, 1), z = S::variable(Interval(5.0), 2);
  const S f = sin(x) * y / sqrt(S(1.0) + x * x) + cos(x * y) / (S(2.0) + y) + S(0.0) * z;
  auto fd = [](double a, double b) { return std::sin(a) * b / std::sqrt(1 + a * a) + std::cos(a * b) / (2 + b); };
  const double h = 1e-4, slack = 1e-6;
  auto in = [&](const Interval& I, double v) { return I.lo - slack <= v && v <= I.hi + slack; };
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 12; ++j) {
      const double a = 0.3 + 0.001 * i, b = 1.0 + 0.0025 * j;
      const double hxx = (fd(a + h, b) - 2 * fd(a, b) + fd(a - h, b)) / (h * h);
      const double hyy = (fd(a, b + h) - 2 * fd(a, b) + fd(a, b - h)) / (h * h);
      const double hxy = (fd(a + h, b + h) - fd(a + h, b - h) - fd(a - h, b + h) + fd(a - h, b - h)) / (4 * h * h);
      EXPECT_TRUE(f.v.contains(fd(a, b)));
      EXPECT_TRUE(in(f.g[0], (fd(a + h, b) - fd(a - h, b)) / (2 * h)));
      EXPECT_TRUE(in(f.h[S::pair(0, 0)], hxx)) << a << " " << b << " " << hxx;
      EXPECT_TRUE(in(f.h[S::pair(1, 1)], hyy)) << a << " " << b << " " << hyy;
      EXPECT_TRUE(in(f.h[S::pair(0, 1)], hxy)) << a << " " << b << " " << hxy;
      EXPECT_TRUE(in(f.h[S::pair(1, 0)], hxy)) << "pair(1, 0), either order: " << a << " " << b << " " << hxy;
    }
  for (int k = 0; k < 3; ++k) EXPECT_LT(f.h[S::pair(k, 2)].mag(), 1e-300);  // 0, outward-rounded
  for (int k = 0; k < 3; ++k) EXPECT_EQ(S::pair(k, 2), S::pair(2, k));
  // Tight: on this small box each second derivative varies by a few percent.
  for (int p : {S::pair(0, 0), S::pair(0, 1), S::pair(1, 1)})
    EXPECT_LT(f.h[p].width(), 0.2 * f.h[p].mag() + 1e-3) << p;
}

// The variable masks (second_order.hpp: operations loop over the variables a value may depend
// on): variables entering at different depths and through every operation (+, -, unary -, *, /,
// a constant factor, sin, cos, sqrt, square) keep their derivatives, checked at a point against
// central differences; the unused variables' entries stay exactly 0.
TEST(Interval, SecondOrderMasksKeepEveryVariablesDerivatives) {
  using S = cdcsynth::SecondOrder<6>;
  const double p[4] = {0.4, -0.7, 1.3, 0.9};
  const int var[4] = {1, 3, 4, 5};  // 0 and 2 unused
  auto f = [](const auto& a, const auto& b, const auto& c, const auto& d, auto sinf, auto cosf, auto sqrtf, auto sq) {
    return sinf(a * b) * (c - d) / sqrtf(sq(d) + 1.0) - (-c) + cosf(b) * 2.0 - a / (c + 3.0);
  };
  auto fd = [&](const double* x) {
    return f(x[0], x[1], x[2], x[3], [](double v) { return std::sin(v); }, [](double v) { return std::cos(v); },
             [](double v) { return std::sqrt(v); }, [](double v) { return v * v; });
  };
  S x[4];
  for (int i = 0; i < 4; ++i) x[i] = S::variable(Interval(p[i]), var[i]);
  const S r = f(x[0], x[1], x[2], x[3], [](const S& v) { return sin(v); }, [](const S& v) { return cos(v); },
                [](const S& v) { return sqrt(v); }, [](const S& v) { return cdcsynth::square(v); });
  const double h = 1e-4, slack = 1e-5;
  auto at = [&](int i, double di, int j, double dj) {
    double y[4] = {p[0], p[1], p[2], p[3]};
    y[i] += di, y[j] += dj;
    return fd(y);
  };
  for (int i = 0; i < 4; ++i) {
    const double g = (at(i, h, i, 0) - at(i, -h, i, 0)) / (2 * h);
    EXPECT_NEAR(r.g[var[i]].mid(), g, slack) << i;
    for (int j = i; j < 4; ++j) {
      const double hij = i == j ? (at(i, h, i, 0) - 2 * fd(p) + at(i, -h, i, 0)) / (h * h)
                                : (at(i, h, j, h) - at(i, h, j, -h) - at(i, -h, j, h) + at(i, -h, j, -h)) / (4 * h * h);
      EXPECT_NEAR(r.h[S::pair(var[i], var[j])].mid(), hij, 1e-4) << i << " " << j;
      EXPECT_LT(r.h[S::pair(var[i], var[j])].width(), 1e-12) << i << " " << j;  // a point: tight
    }
  }
  for (int u : {0, 2}) {
    EXPECT_EQ(r.g[u].mag(), 0.0) << u;
    for (int k = 0; k < 6; ++k) EXPECT_EQ(r.h[S::pair(u, k)].mag(), 0.0) << u << " " << k;
  }
}

// FirstOrder and SecondOrder store their entries as arrays of ends and compute them with
// interval_detail's kernels (vectorised loops); each entry must be the Interval formula's, to
// the bit, and SecondOrder's entries outside its mask exactly 0 (a kernel computes 0 * x as a
// tiny interval, which clear_outside has to undo).
TEST(Interval, ArrayFormsMatchTheIntervalFormulasToTheBit) {
  constexpr int K = 7;
  using F = cdcsynth::FirstOrder<K>;
  using S = cdcsynth::SecondOrder<K>;
  std::mt19937_64 rng(11);
  auto rnd = [&]() {
    const double a = random_double(rng), b = random_double(rng);
    return Interval(std::min(a, b), std::max(a, b));
  };
  auto same = [](const Interval& a, const Interval& b) { return a.lo == b.lo && a.hi == b.hi; };
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    F fa, fb;
    fa.v = rnd(), fb.v = rnd();
    for (int k = 0; k < K; ++k) fa.g[k] = rnd(), fb.g[k] = rnd();
    const F prod = fa * fb, sum = fa + fb, diff = fa - fb, neg = -fa, quot = fa / fb, sn = sin(fa);
    for (int k = 0; k < K; ++k) {
      EXPECT_TRUE(same(prod.g[k], fa.g[k] * fb.v + fa.v * fb.g[k])) << trial << " " << k;
      EXPECT_TRUE(same(sum.g[k], fa.g[k] + fb.g[k]));
      EXPECT_TRUE(same(diff.g[k], fa.g[k] - fb.g[k]));
      EXPECT_TRUE(same(neg.g[k], -fa.g[k]));
      EXPECT_TRUE(same(quot.g[k], (fa.g[k] - quot.v * fb.g[k]) / fb.v));
      EXPECT_TRUE(same(sn.g[k], cos(fa.v) * fa.g[k]));
      ++checked;
    }
    S a, b;
    a.v = rnd(), b.v = rnd();
    a.order = 1 + trial % 2, b.order = 1 + (trial / 2) % 2;
    a.mask = static_cast<S::Mask>(rng() & S::kFull), b.mask = static_cast<S::Mask>(rng() & S::kFull);
    for (int k = 0; k < K; ++k) {
      if (a.mask >> k & 1) a.g[k] = rnd();
      if (b.mask >> k & 1) b.g[k] = rnd();
      for (int l = k; l < K; ++l) {
        if (a.order == 2 && (a.mask >> k & 1) && (a.mask >> l & 1)) a.h[S::pair(k, l)] = rnd();
        if (b.order == 2 && (b.mask >> k & 1) && (b.mask >> l & 1)) b.h[S::pair(k, l)] = rnd();
      }
    }
    const Interval c = rnd(), d1 = rnd(), d2 = rnd();
    const S p = a * b, q = a + b, m = a - b, n = -a, sc = S::scaled(a, c), ap = S::apply(a, c, d1, d2);
    const S::Mask ab = a.mask | b.mask;
    for (int k = 0; k < K; ++k) {
      const bool in_ab = ab >> k & 1, in_a = a.mask >> k & 1;
      EXPECT_TRUE(same(p.g[k], in_ab ? a.g[k] * b.v + a.v * b.g[k] : Interval(0.0))) << trial << " " << k;
      EXPECT_TRUE(same(q.g[k], in_ab ? a.g[k] + b.g[k] : Interval(0.0)));
      EXPECT_TRUE(same(m.g[k], in_ab ? a.g[k] - b.g[k] : Interval(0.0)));
      EXPECT_TRUE(same(n.g[k], in_a ? -a.g[k] : Interval(0.0)));
      EXPECT_TRUE(same(sc.g[k], in_a ? a.g[k] * c : Interval(0.0)));
      EXPECT_TRUE(same(ap.g[k], in_a ? d1 * a.g[k] : Interval(0.0)));
      for (int l = k; l < K; ++l) {
        const int pp = S::pair(k, l);
        const bool both_ab = in_ab && (ab >> l & 1), both_a = in_a && (a.mask >> l & 1);
        const Interval x = a.g[k] * b.g[l] + a.g[l] * b.g[k];
        Interval want = x;
        if (a.order == 2 && b.order == 2) want = a.h[pp] * b.v + a.v * b.h[pp] + x;
        else if (a.order == 2) want = a.h[pp] * b.v + x;
        else if (b.order == 2) want = a.v * b.h[pp] + x;
        EXPECT_TRUE(same(p.h[pp], both_ab ? want : Interval(0.0))) << trial << " " << k << " " << l;
        const bool second = std::max(a.order, b.order) == 2;
        EXPECT_TRUE(same(q.h[pp], both_ab && second ? a.h[pp] + b.h[pp] : Interval(0.0)));
        EXPECT_TRUE(same(m.h[pp], both_ab && second ? a.h[pp] - b.h[pp] : Interval(0.0)));
        EXPECT_TRUE(same(n.h[pp], both_a && a.order == 2 ? -a.h[pp] : Interval(0.0)));
        EXPECT_TRUE(same(sc.h[pp], both_a && a.order == 2 ? a.h[pp] * c : Interval(0.0)));
        const Interval dk = d2 * a.g[k];
        const Interval want_ap = a.order == 2 ? d1 * a.h[pp] + dk * a.g[l] : dk * a.g[l];
        EXPECT_TRUE(same(ap.h[pp], both_a ? want_ap : Interval(0.0))) << trial << " " << k << " " << l;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300 * (K + K * (K + 1) / 2) - 1);
}

}  // namespace
