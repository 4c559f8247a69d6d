#pragma once
// Interval arithmetic with outward rounding, usable as the dynamics engine's scalar.
//
// Rounding: every operation is computed in the default IEEE round-to-nearest mode and its
// result r is then moved one step outward, lo = down(r) <= pred(r), hi = up(r) >= succ(r).
// IEEE 754 gives |exact - r| <= ulp(r)/2 for +, -, *, / and sqrt (correctly rounded), so
// the exact result lies in [pred(r), succ(r)]. No rounding-mode switch is needed (which
// compilers may reorder or fold away), and the code stays thread-safe and vectorisable.
// down/up use r -/+ (|r| 2^-52 + 2^-1074): |r| 2^-52 >= ulp(r) for every finite r, the
// 2^-1074 covers r = 0 and subnormals, and rounding the sum to nearest cannot come back
// past pred(r)/succ(r) because those are doubles themselves (rounding is monotone).
// Translation units using this header must not contract a*b+c into fma across the
// down()/up() steps: the library builds them with -ffp-contract=off (CMakeLists.txt).
//
// sin, cos: glibc documents a maximal error of 1 ulp for sin and cos on x86_64 (glibc
// manual, "Errors in Math Functions"); the point values are widened by 4 ulp of the
// result (|y| 2^-50 + 2^-1074) before the outward step. On an interval the extrema at
// k pi/2 are located with a margin covering the error of the double k pi / 2, so an
// extremum is never missed (an extremum counted in error only widens the result).
// See docs/analysis.md, "Certified bounds".
#include <Eigen/Core>
#include <algorithm>
#include <cfloat>
#include <cmath>

namespace cdcsynth {

namespace interval_detail {
// An infinite r (overflow) means the exact result is beyond DBL_MAX: the inner end becomes
// DBL_MAX, the outer one stays infinite.
// Written as a select, not a branch, so that loops over arrays of intervals vectorise; the
// results are the same in every case (r - inf is -inf for r = -inf; r + inf is inf for r = inf;
// a NaN stays NaN).
inline double down(double r) {
  const double d = r - (std::fabs(r) * 0x1p-52 + 0x1p-1074);
  return r == INFINITY ? DBL_MAX : d;
}
inline double up(double r) {
  const double u = r + (std::fabs(r) * 0x1p-52 + 0x1p-1074);
  return r == -INFINITY ? -DBL_MAX : u;
}
}  // namespace interval_detail

struct Interval {
  double lo = 0, hi = 0;
  Interval() = default;
  Interval(double x) : lo(x), hi(x) {}  // NOLINT: implicit, a double is an exact point
  Interval(double a, double b) : lo(a), hi(b) {}

  double mid() const { return 0.5 * lo + 0.5 * hi; }
  double rad() const { return interval_detail::up(0.5 * (hi - lo)); }  // >= half width
  double mag() const { return std::max(std::fabs(lo), std::fabs(hi)); }
  double mig() const { return lo > 0 ? lo : hi < 0 ? -hi : 0.0; }
  double width() const { return hi - lo; }
  bool contains(double x) const { return lo <= x && x <= hi; }
  bool finite() const { return std::isfinite(lo) && std::isfinite(hi); }

  Interval& operator+=(const Interval& o) { return *this = *this + o; }
  Interval& operator-=(const Interval& o) { return *this = *this - o; }
  Interval& operator*=(const Interval& o) { return *this = *this * o; }
  Interval& operator/=(const Interval& o) { return *this = *this / o; }

  friend Interval operator+(const Interval& a, const Interval& b) {
    return {interval_detail::down(a.lo + b.lo), interval_detail::up(a.hi + b.hi)};
  }
  friend Interval operator-(const Interval& a, const Interval& b) {
    return {interval_detail::down(a.lo - b.hi), interval_detail::up(a.hi - b.lo)};
  }
  friend Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }  // exact
  friend Interval operator*(const Interval& a, const Interval& b) {
    const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
    return {interval_detail::down(std::min(std::min(p1, p2), std::min(p3, p4))),
            interval_detail::up(std::max(std::max(p1, p2), std::max(p3, p4)))};
  }
  friend Interval operator/(const Interval& a, const Interval& b) {
    if (!(b.lo > 0 || b.hi < 0)) return {-INFINITY, INFINITY};
    const double p1 = a.lo / b.lo, p2 = a.lo / b.hi, p3 = a.hi / b.lo, p4 = a.hi / b.hi;
    return {interval_detail::down(std::min(std::min(p1, p2), std::min(p3, p4))),
            interval_detail::up(std::max(std::max(p1, p2), std::max(p3, p4)))};
  }
  // Eigen needs comparisons only for pivoting and sorting, which the engine never does on
  // intervals; these compare certainly (every member).
  friend bool operator<(const Interval& a, const Interval& b) { return a.hi < b.lo; }
  friend bool operator>(const Interval& a, const Interval& b) { return a.lo > b.hi; }
  friend bool operator==(const Interval& a, const Interval& b) { return a.lo == b.lo && a.hi == b.hi; }
  friend bool operator!=(const Interval& a, const Interval& b) { return !(a == b); }
};

/// c x for a double c (an exact point): the same interval as Interval(c) * x, from two
/// products instead of four.
inline Interval scale(double c, const Interval& x) {
  const double p1 = c * x.lo, p2 = c * x.hi;
  return {interval_detail::down(std::min(p1, p2)), interval_detail::up(std::max(p1, p2))};
}

/// x [-r, r] for r >= 0: the same interval as x * Interval(-r, r) (the four products are
/// +-mag(x) r, and negation is exact), from one product.
inline Interval symmetric(const Interval& x, double r) {
  const double u = interval_detail::up(x.mag() * r);
  return {-u, u};
}

/// The smallest interval containing both.
inline Interval hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}
/// Intersection; the caller knows both contain the same exact value (so it is not empty).
inline Interval intersect(const Interval& a, const Interval& b) {
  return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
}

inline Interval sqr(const Interval& a) {
  const double l = a.mig(), h = a.mag();
  return {interval_detail::down(l * l) < 0 ? 0.0 : interval_detail::down(l * l),
          interval_detail::up(h * h)};
}

/// sqrt of the non-negative part (a lower end below 0 is taken as 0: callers that need a
/// positive argument, such as the Cholesky pivots, check it first).
inline Interval sqrt(const Interval& a) {
  const double l = a.lo > 0 ? interval_detail::down(std::sqrt(a.lo)) : 0.0;
  return {l < 0 ? 0.0 : l, interval_detail::up(std::sqrt(std::max(a.hi, 0.0)))};
}

inline Interval abs(const Interval& a) { return {a.mig(), a.mag()}; }

namespace interval_detail {
// Enclosure of a libm sin/cos value: 4 ulp of the result, then one outward step.
inline Interval widen_libm(double y) {
  const double e = std::fabs(y) * 0x1p-50 + 0x1p-1074;
  return {std::max(-1.0, down(y - e)), std::min(1.0, up(y + e))};
}
// Whether an exact critical point (k + shift) pi/2 may lie in [lo, hi]. The double
// c = (k + shift) * (pi/2 rounded) differs from the exact value by less than
// |k + shift| * 2^-52 + ulp(c) <= 4e-16 (1 + |c|); the margin 1e-14 (1 + |c|) covers it.
inline bool may_contain(double lo, double hi, double k) {
  const double c = k * 1.5707963267948966;
  const double margin = 1e-14 * (1.0 + std::fabs(c));
  return c + margin >= lo && c - margin <= hi;
}
// Extrema of sin at (2j + 1) pi/2 (max for j even), of cos at j pi (max for j even):
// both are points m pi/2 with m odd (sin) or even (cos); value +1 when m = 1 or 0 mod 4.
template <bool IsCos>
inline Interval trig(const Interval& x) {
  if (!(x.hi - x.lo < 6.0) || !(std::fabs(x.lo) < 1e6) || !(std::fabs(x.hi) < 1e6))
    return {-1.0, 1.0};
  const Interval a = widen_libm(IsCos ? std::cos(x.lo) : std::sin(x.lo));
  const Interval b = widen_libm(IsCos ? std::cos(x.hi) : std::sin(x.hi));
  Interval r = hull(a, b);
  const double m0 = std::floor(x.lo / 1.5707963267948966) - 1;
  const double m1 = std::ceil(x.hi / 1.5707963267948966) + 1;
  for (double m = m0; m <= m1; m += 1) {
    const long mi = static_cast<long>(m);
    const long mod4 = ((mi % 4) + 4) % 4;
    const bool critical = IsCos ? mod4 % 2 == 0 : mod4 % 2 == 1;
    if (!critical || !may_contain(x.lo, x.hi, m)) continue;
    const bool maximum = IsCos ? mod4 == 0 : mod4 == 1;
    if (maximum) r.hi = 1.0; else r.lo = -1.0;
  }
  return r;
}
}  // namespace interval_detail

inline Interval sin(const Interval& x) { return interval_detail::trig<false>(x); }
inline Interval cos(const Interval& x) { return interval_detail::trig<true>(x); }

/// An enclosure of pi.
inline Interval pi_interval() { return {3.141592653589793, 3.1415926535897936}; }

}  // namespace cdcsynth

namespace Eigen {
template <>
struct NumTraits<cdcsynth::Interval> : NumTraits<double> {
  using Real = cdcsynth::Interval;
  using NonInteger = cdcsynth::Interval;
  using Nested = cdcsynth::Interval;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 2,
         AddCost = 4, MulCost = 8 };
};
}  // namespace Eigen
