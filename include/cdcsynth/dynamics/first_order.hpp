#pragma once
// First-order interval form: an interval value and an interval gradient, propagated by
// forward-mode differentiation with outward-rounded interval arithmetic. Evaluated on a
// box X with the seeds dx_j/dx_k = delta_jk, the value is the natural interval extension
// f(X) and the gradient encloses {grad f(x) : x in X}, which gives the mean-value
// (centred) form f(X) subset f(c) + sum_k G_k (X_k - c_k).
// K is the maximal number of variables; the loops run over all K (unused entries are 0).
// The gradient is stored as two arrays of ends (IntervalArray), so that its loops vectorise.
#include "cdcsynth/dynamics/interval.hpp"
#include "cdcsynth/dynamics/interval_array.hpp"

namespace cdcsynth {

template <int K>
struct FirstOrder {
  Interval v;
  IntervalArray<K> g;  // g[k]: an Interval (const) or a reference to one (interval_array.hpp)
  FirstOrder() = default;
  FirstOrder(double x) : v(x) {}            // NOLINT: a constant
  FirstOrder(const Interval& x) : v(x) {}   // NOLINT: a constant
  /// The gradient left unset: for results whose every gradient entry is written next.
  explicit FirstOrder(NoInit t) : g(t) {}
  static FirstOrder variable(const Interval& x, int k) {
    FirstOrder r(x);
    r.g[k] = Interval(1.0);
    return r;
  }

  // In place (each entry reads and writes only its own index): no temporary to copy back.
  FirstOrder& operator+=(const FirstOrder& o) {
    v = v + o.v;
    for (int k = 0; k < K; ++k) interval_detail::add(g.lo[k], g.hi[k], o.g.lo[k], o.g.hi[k], g.lo[k], g.hi[k]);
    return *this;
  }
  FirstOrder& operator-=(const FirstOrder& o) {
    v = v - o.v;
    for (int k = 0; k < K; ++k) interval_detail::sub(g.lo[k], g.hi[k], o.g.lo[k], o.g.hi[k], g.lo[k], g.hi[k]);
    return *this;
  }
  FirstOrder& operator*=(const FirstOrder& o) { return *this = *this * o; }
  FirstOrder& operator/=(const FirstOrder& o) { return *this = *this / o; }

  // The loops run over the two arrays of ends (interval_detail's kernels: the operations of
  // Interval in the same order), so they vectorise.
  friend FirstOrder operator+(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r{NoInit{}};
    r.v = a.v + b.v;
    for (int k = 0; k < K; ++k) interval_detail::add(a.g.lo[k], a.g.hi[k], b.g.lo[k], b.g.hi[k], r.g.lo[k], r.g.hi[k]);
    return r;
  }
  friend FirstOrder operator-(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r{NoInit{}};
    r.v = a.v - b.v;
    for (int k = 0; k < K; ++k) interval_detail::sub(a.g.lo[k], a.g.hi[k], b.g.lo[k], b.g.hi[k], r.g.lo[k], r.g.hi[k]);
    return r;
  }
  friend FirstOrder operator-(const FirstOrder& a) {
    FirstOrder r{NoInit{}};
    r.v = -a.v;
    for (int k = 0; k < K; ++k) r.g.lo[k] = -a.g.hi[k], r.g.hi[k] = -a.g.lo[k];
    return r;
  }
  friend FirstOrder operator*(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r{NoInit{}};
    r.v = a.v * b.v;
    // g = a.g b.v + a.v b.g
    for (int k = 0; k < K; ++k) {
      double l1, h1, l2, h2;
      interval_detail::mul(a.g.lo[k], a.g.hi[k], b.v.lo, b.v.hi, l1, h1);
      interval_detail::mul(a.v.lo, a.v.hi, b.g.lo[k], b.g.hi[k], l2, h2);
      interval_detail::add(l1, h1, l2, h2, r.g.lo[k], r.g.hi[k]);
    }
    return r;
  }
  friend FirstOrder operator/(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r{NoInit{}};
    r.v = a.v / b.v;
    // (a/b)' = (a' - (a/b) b') / b, with a/b enclosed by r.v over the box
    if (!(b.v.lo > 0 || b.v.hi < 0)) {
      for (int k = 0; k < K; ++k) r.g.lo[k] = -INFINITY, r.g.hi[k] = INFINITY;
      return r;
    }
    for (int k = 0; k < K; ++k) {
      double l1, h1, l2, h2;
      interval_detail::mul(r.v.lo, r.v.hi, b.g.lo[k], b.g.hi[k], l1, h1);
      interval_detail::sub(a.g.lo[k], a.g.hi[k], l1, h1, l2, h2);
      interval_detail::div(l2, h2, b.v.lo, b.v.hi, r.g.lo[k], r.g.hi[k]);
    }
    return r;
  }
  /// f(a) by the chain rule: the value v (f over a's value) and the gradient c a.g, c an
  /// enclosure of f' over a's value.
  static FirstOrder gradient_scaled(const FirstOrder& a, const Interval& v, const Interval& c) {
    FirstOrder r{NoInit{}};
    r.v = v;
    for (int k = 0; k < K; ++k) interval_detail::mul(c.lo, c.hi, a.g.lo[k], a.g.hi[k], r.g.lo[k], r.g.hi[k]);
    return r;
  }
  friend bool operator<(const FirstOrder& a, const FirstOrder& b) { return a.v < b.v; }
  friend bool operator>(const FirstOrder& a, const FirstOrder& b) { return a.v > b.v; }
  friend bool operator==(const FirstOrder& a, const FirstOrder& b) { return a.v == b.v; }
  friend bool operator!=(const FirstOrder& a, const FirstOrder& b) { return a.v != b.v; }
};

template <int K>
FirstOrder<K> sqrt(const FirstOrder<K>& a) {
  FirstOrder<K> r{NoInit{}};
  r.v = sqrt(a.v);
  const Interval d = Interval(2.0) * r.v;
  if (!(d.lo > 0 || d.hi < 0)) {
    for (int k = 0; k < K; ++k) r.g.lo[k] = -INFINITY, r.g.hi[k] = INFINITY;
    return r;
  }
  for (int k = 0; k < K; ++k) interval_detail::div(a.g.lo[k], a.g.hi[k], d.lo, d.hi, r.g.lo[k], r.g.hi[k]);
  return r;
}
template <int K>
FirstOrder<K> sin(const FirstOrder<K>& a) {
  return FirstOrder<K>::gradient_scaled(a, sin(a.v), cos(a.v));
}
template <int K>
FirstOrder<K> cos(const FirstOrder<K>& a) {
  return FirstOrder<K>::gradient_scaled(a, cos(a.v), -sin(a.v));
}

}  // namespace cdcsynth

namespace Eigen {
template <int K>
struct NumTraits<cdcsynth::FirstOrder<K>> : NumTraits<double> {
  using Real = cdcsynth::FirstOrder<K>;
  using NonInteger = cdcsynth::FirstOrder<K>;
  using Nested = cdcsynth::FirstOrder<K>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = K,
         AddCost = 4 * K, MulCost = 16 * K };
};
}  // namespace Eigen
