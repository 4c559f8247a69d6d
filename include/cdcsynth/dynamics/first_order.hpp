#pragma once
// First-order interval form: an interval value and an interval gradient, propagated by
// forward-mode differentiation with outward-rounded interval arithmetic. Evaluated on a
// box X with the seeds dx_j/dx_k = delta_jk, the value is the natural interval extension
// f(X) and the gradient encloses {grad f(x) : x in X}, which gives the mean-value
// (centred) form f(X) subset f(c) + sum_k G_k (X_k - c_k).
// K is the maximal number of variables; the loops run over all K (unused entries are 0).
#include <array>

#include "cdcsynth/dynamics/interval.hpp"

namespace cdcsynth {

template <int K>
struct FirstOrder {
  Interval v;
  std::array<Interval, K> g{};
  FirstOrder() = default;
  FirstOrder(double x) : v(x) {}            // NOLINT: a constant
  FirstOrder(const Interval& x) : v(x) {}   // NOLINT: a constant
  static FirstOrder variable(const Interval& x, int k) {
    FirstOrder r(x);
    r.g[k] = Interval(1.0);
    return r;
  }

  FirstOrder& operator+=(const FirstOrder& o) { return *this = *this + o; }
  FirstOrder& operator-=(const FirstOrder& o) { return *this = *this - o; }
  FirstOrder& operator*=(const FirstOrder& o) { return *this = *this * o; }
  FirstOrder& operator/=(const FirstOrder& o) { return *this = *this / o; }

  friend FirstOrder operator+(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r;
    r.v = a.v + b.v;
    for (int k = 0; k < K; ++k) r.g[k] = a.g[k] + b.g[k];
    return r;
  }
  friend FirstOrder operator-(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r;
    r.v = a.v - b.v;
    for (int k = 0; k < K; ++k) r.g[k] = a.g[k] - b.g[k];
    return r;
  }
  friend FirstOrder operator-(const FirstOrder& a) {
    FirstOrder r;
    r.v = -a.v;
    for (int k = 0; k < K; ++k) r.g[k] = -a.g[k];
    return r;
  }
  friend FirstOrder operator*(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r;
    r.v = a.v * b.v;
    for (int k = 0; k < K; ++k) r.g[k] = a.g[k] * b.v + a.v * b.g[k];
    return r;
  }
  friend FirstOrder operator/(const FirstOrder& a, const FirstOrder& b) {
    FirstOrder r;
    r.v = a.v / b.v;
    // (a/b)' = (a' - (a/b) b') / b, with a/b enclosed by r.v over the box
    for (int k = 0; k < K; ++k) r.g[k] = (a.g[k] - r.v * b.g[k]) / b.v;
    return r;
  }
  friend bool operator<(const FirstOrder& a, const FirstOrder& b) { return a.v < b.v; }
  friend bool operator>(const FirstOrder& a, const FirstOrder& b) { return a.v > b.v; }
  friend bool operator==(const FirstOrder& a, const FirstOrder& b) { return a.v == b.v; }
  friend bool operator!=(const FirstOrder& a, const FirstOrder& b) { return a.v != b.v; }
};

template <int K>
FirstOrder<K> sqrt(const FirstOrder<K>& a) {
  FirstOrder<K> r;
  r.v = sqrt(a.v);
  const Interval d = Interval(2.0) * r.v;
  for (int k = 0; k < K; ++k) r.g[k] = a.g[k] / d;
  return r;
}
template <int K>
FirstOrder<K> sin(const FirstOrder<K>& a) {
  FirstOrder<K> r;
  r.v = sin(a.v);
  const Interval c = cos(a.v);
  for (int k = 0; k < K; ++k) r.g[k] = c * a.g[k];
  return r;
}
template <int K>
FirstOrder<K> cos(const FirstOrder<K>& a) {
  FirstOrder<K> r;
  r.v = cos(a.v);
  const Interval s = -sin(a.v);
  for (int k = 0; k < K; ++k) r.g[k] = s * a.g[k];
  return r;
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
