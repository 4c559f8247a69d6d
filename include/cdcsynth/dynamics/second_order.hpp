#pragma once
// Second-order interval form: an interval value, gradient and Hessian, propagated by
// forward-mode differentiation with outward-rounded interval arithmetic. Evaluated on a box X
// with the seeds dx_j/dx_k = delta_jk, the Hessian encloses {H f(x) : x in X}. Its use
// (certify.cpp): a centred enclosure of the gradient over the box, grad f(c) + H(X) (X - c),
// whose excess over the true range shrinks quadratically with the box, where the gradient's
// own (natural) enclosure keeps a constant factor (the dependency of the products in the
// Newton-Euler chain: 7-90 on paper3dof's boxes, docs/analysis.md §4a, "Second-order forms").
// K is the maximal number of variables; the Hessian's upper triangle is stored row by row.
#include <algorithm>
#include <array>

#include "cdcsynth/dynamics/interval.hpp"

namespace cdcsynth {

template <int K>
struct SecondOrder {
  static constexpr int kPairs = K * (K + 1) / 2;
  /// The index of the pair (k, l) in h, either order (the Hessian is symmetric; the upper
  /// triangle's formula alone would give another pair's entry for k > l).
  static constexpr int pair(int k, int l) {
    return k <= l ? k * K - k * (k - 1) / 2 + (l - k) : l * K - l * (l - 1) / 2 + (k - l);
  }

  Interval v;
  std::array<Interval, K> g{};
  std::array<Interval, kPairs> h{};
  // What is known to be zero, for the products' fast paths: 0 a constant (g and h zero),
  // 1 affine (h zero), 2 neither. g and h always hold their values (zeros included); code
  // that writes them directly sets 2.
  unsigned char order = 0;
  SecondOrder() = default;
  SecondOrder(double x) : v(x) {}           // NOLINT: a constant
  SecondOrder(const Interval& x) : v(x) {}  // NOLINT: a constant
  static SecondOrder variable(const Interval& x, int k) {
    SecondOrder r(x);
    r.g[k] = Interval(1.0);
    r.order = 1;
    return r;
  }

  SecondOrder& operator+=(const SecondOrder& o) { return *this = *this + o; }
  SecondOrder& operator-=(const SecondOrder& o) { return *this = *this - o; }
  SecondOrder& operator*=(const SecondOrder& o) { return *this = *this * o; }
  SecondOrder& operator/=(const SecondOrder& o) { return *this = *this / o; }

  friend SecondOrder operator+(const SecondOrder& a, const SecondOrder& b) {
    SecondOrder r;
    r.v = a.v + b.v;
    r.order = std::max(a.order, b.order);
    if (r.order == 0) return r;
    for (int k = 0; k < K; ++k) r.g[k] = a.g[k] + b.g[k];
    if (r.order == 2)
      for (int p = 0; p < kPairs; ++p) r.h[p] = a.h[p] + b.h[p];
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a, const SecondOrder& b) {
    SecondOrder r;
    r.v = a.v - b.v;
    r.order = std::max(a.order, b.order);
    if (r.order == 0) return r;
    for (int k = 0; k < K; ++k) r.g[k] = a.g[k] - b.g[k];
    if (r.order == 2)
      for (int p = 0; p < kPairs; ++p) r.h[p] = a.h[p] - b.h[p];
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a) {
    SecondOrder r;
    r.v = -a.v;
    r.order = a.order;
    if (r.order == 0) return r;
    for (int k = 0; k < K; ++k) r.g[k] = -a.g[k];
    if (r.order == 2)
      for (int p = 0; p < kPairs; ++p) r.h[p] = -a.h[p];
    return r;
  }
  // (ab)_kl = a_kl b + a b_kl + a_k b_l + a_l b_k
  friend SecondOrder operator*(const SecondOrder& a, const SecondOrder& b) {
    if (a.order == 0) return scaled(b, a.v);
    if (b.order == 0) return scaled(a, b.v);
    SecondOrder r;
    r.v = a.v * b.v;
    r.order = 2;
    for (int k = 0; k < K; ++k) r.g[k] = a.g[k] * b.v + a.v * b.g[k];
    if (a.order == 1 && b.order == 1) {
      for (int k = 0, p = 0; k < K; ++k)
        for (int l = k; l < K; ++l, ++p) r.h[p] = a.g[k] * b.g[l] + a.g[l] * b.g[k];
    } else if (a.order == 1) {
      for (int k = 0, p = 0; k < K; ++k)
        for (int l = k; l < K; ++l, ++p) r.h[p] = a.v * b.h[p] + (a.g[k] * b.g[l] + a.g[l] * b.g[k]);
    } else if (b.order == 1) {
      for (int k = 0, p = 0; k < K; ++k)
        for (int l = k; l < K; ++l, ++p) r.h[p] = a.h[p] * b.v + (a.g[k] * b.g[l] + a.g[l] * b.g[k]);
    } else {
      for (int k = 0, p = 0; k < K; ++k)
        for (int l = k; l < K; ++l, ++p) r.h[p] = a.h[p] * b.v + a.v * b.h[p] + (a.g[k] * b.g[l] + a.g[l] * b.g[k]);
    }
    return r;
  }
  friend SecondOrder operator/(const SecondOrder& a, const SecondOrder& b) {
    // a * (1/b), with 1/b by the chain rule: f' = -1/b^2, f'' = 2/b^3 over b's enclosure
    const Interval inv = Interval(1.0) / b.v;
    const Interval d1 = -sqr(inv), d2 = Interval(2.0) * sqr(inv) * inv;
    return a * apply(b, inv, d1, d2);
  }
  friend bool operator<(const SecondOrder& a, const SecondOrder& b) { return a.v < b.v; }
  friend bool operator>(const SecondOrder& a, const SecondOrder& b) { return a.v > b.v; }
  friend bool operator==(const SecondOrder& a, const SecondOrder& b) { return a.v == b.v; }
  friend bool operator!=(const SecondOrder& a, const SecondOrder& b) { return a.v != b.v; }

  /// a times a constant c.
  static SecondOrder scaled(const SecondOrder& a, const Interval& c) {
    SecondOrder r;
    r.v = a.v * c;
    r.order = a.order;
    if (r.order == 0) return r;
    for (int k = 0; k < K; ++k) r.g[k] = a.g[k] * c;
    if (r.order == 2)
      for (int p = 0; p < kPairs; ++p) r.h[p] = a.h[p] * c;
    return r;
  }
  /// f(a) given f(a.v), f'(a.v) and f''(a.v) enclosed over a's value: (f o a)_k = f' a_k,
  /// (f o a)_kl = f' a_kl + f'' a_k a_l.
  static SecondOrder apply(const SecondOrder& a, const Interval& f, const Interval& d1, const Interval& d2) {
    SecondOrder r;
    r.v = f;
    if (a.order == 0) return r;
    r.order = 2;
    for (int k = 0; k < K; ++k) r.g[k] = d1 * a.g[k];
    for (int k = 0, p = 0; k < K; ++k) {
      const Interval dk = d2 * a.g[k];
      if (a.order == 2)
        for (int l = k; l < K; ++l, ++p) r.h[p] = d1 * a.h[p] + dk * a.g[l];
      else
        for (int l = k; l < K; ++l, ++p) r.h[p] = dk * a.g[l];
    }
    return r;
  }
};

template <int K>
SecondOrder<K> sqrt(const SecondOrder<K>& a) {
  const Interval f = sqrt(a.v);
  const Interval d1 = Interval(1.0) / (Interval(2.0) * f);
  const Interval d2 = -(d1 / (Interval(2.0) * a.v));  // -1 / (4 a^(3/2))
  return SecondOrder<K>::apply(a, f, d1, d2);
}
template <int K>
SecondOrder<K> sin(const SecondOrder<K>& a) {
  const Interval s = sin(a.v);
  return SecondOrder<K>::apply(a, s, cos(a.v), -s);
}
template <int K>
SecondOrder<K> cos(const SecondOrder<K>& a) {
  const Interval c = cos(a.v);
  return SecondOrder<K>::apply(a, c, -sin(a.v), -c);
}

}  // namespace cdcsynth

namespace Eigen {
template <int K>
struct NumTraits<cdcsynth::SecondOrder<K>> : NumTraits<double> {
  using Real = cdcsynth::SecondOrder<K>;
  using NonInteger = cdcsynth::SecondOrder<K>;
  using Nested = cdcsynth::SecondOrder<K>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = K * K,
         AddCost = 4 * K * K, MulCost = 16 * K * K };
};
}  // namespace Eigen
