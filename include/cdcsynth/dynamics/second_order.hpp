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
#include <cstdint>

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
  // that writes them directly sets 2 and `mask` = kFull.
  unsigned char order = 0;
  // The variables the value may depend on: g_k is exactly 0 for k not in mask, and h_kl for k
  // or l not in it (an arm's links depend on a few of the variables each: its own joint,
  // parameters, and t). Operations loop over the mask's bits only; they never write an entry
  // outside it, and every object starts with all entries exactly 0.
  using Mask = std::uint32_t;
  static_assert(K <= 32, "the variable mask has 32 bits");
  static constexpr Mask kFull = K == 32 ? ~Mask(0) : (Mask(1) << K) - 1;
  Mask mask = 0;
  SecondOrder() = default;
  SecondOrder(double x) : v(x) {}           // NOLINT: a constant
  SecondOrder(const Interval& x) : v(x) {}  // NOLINT: a constant
  static SecondOrder variable(const Interval& x, int k) {
    SecondOrder r(x);
    r.g[k] = Interval(1.0);
    r.order = 1;
    r.mask = Mask(1) << k;
    return r;
  }
  /// The indices of m's bits, ascending; returns their number.
  static int bits(Mask m, int* idx) {
    int c = 0;
    for (; m; m &= m - 1) idx[c++] = __builtin_ctz(m);
    return c;
  }
  /// pair(k, l) for k <= l: row_start(k) + l.
  static constexpr int row_start(int k) { return k * K - k * (k - 1) / 2 - k; }

  SecondOrder& operator+=(const SecondOrder& o) { return *this = *this + o; }
  SecondOrder& operator-=(const SecondOrder& o) { return *this = *this - o; }
  SecondOrder& operator*=(const SecondOrder& o) { return *this = *this * o; }
  SecondOrder& operator/=(const SecondOrder& o) { return *this = *this / o; }

  friend SecondOrder operator+(const SecondOrder& a, const SecondOrder& b) {
    SecondOrder r;
    r.v = a.v + b.v;
    r.order = std::max(a.order, b.order);
    if (r.order == 0) return r;
    r.mask = a.mask | b.mask;
    int idx[K];
    const int c = bits(r.mask, idx);
    for (int i = 0; i < c; ++i) r.g[idx[i]] = a.g[idx[i]] + b.g[idx[i]];
    if (r.order == 2)
      for (int i = 0; i < c; ++i) {
        const int row = row_start(idx[i]);
        for (int j = i; j < c; ++j) r.h[row + idx[j]] = a.h[row + idx[j]] + b.h[row + idx[j]];
      }
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a, const SecondOrder& b) {
    SecondOrder r;
    r.v = a.v - b.v;
    r.order = std::max(a.order, b.order);
    if (r.order == 0) return r;
    r.mask = a.mask | b.mask;
    int idx[K];
    const int c = bits(r.mask, idx);
    for (int i = 0; i < c; ++i) r.g[idx[i]] = a.g[idx[i]] - b.g[idx[i]];
    if (r.order == 2)
      for (int i = 0; i < c; ++i) {
        const int row = row_start(idx[i]);
        for (int j = i; j < c; ++j) r.h[row + idx[j]] = a.h[row + idx[j]] - b.h[row + idx[j]];
      }
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a) {
    SecondOrder r;
    r.v = -a.v;
    r.order = a.order;
    if (r.order == 0) return r;
    r.mask = a.mask;
    int idx[K];
    const int c = bits(r.mask, idx);
    for (int i = 0; i < c; ++i) r.g[idx[i]] = -a.g[idx[i]];
    if (r.order == 2)
      for (int i = 0; i < c; ++i) {
        const int row = row_start(idx[i]);
        for (int j = i; j < c; ++j) r.h[row + idx[j]] = -a.h[row + idx[j]];
      }
    return r;
  }
  // (ab)_kl = a_kl b + a b_kl + a_k b_l + a_l b_k
  friend SecondOrder operator*(const SecondOrder& a, const SecondOrder& b) {
    if (a.order == 0) return scaled(b, a.v);
    if (b.order == 0) return scaled(a, b.v);
    SecondOrder r;
    r.v = a.v * b.v;
    r.order = 2;
    r.mask = a.mask | b.mask;
    int idx[K];
    const int c = bits(r.mask, idx);
    for (int i = 0; i < c; ++i) r.g[idx[i]] = a.g[idx[i]] * b.v + a.v * b.g[idx[i]];
    auto pairs = [&](auto term) {
      for (int i = 0; i < c; ++i) {
        const int k = idx[i], row = row_start(k);
        for (int j = i; j < c; ++j) {
          const int l = idx[j];
          r.h[row + l] = term(row + l, a.g[k] * b.g[l] + a.g[l] * b.g[k]);
        }
      }
    };
    if (a.order == 1 && b.order == 1) pairs([&](int, const Interval& x) { return x; });
    else if (a.order == 1) pairs([&](int p, const Interval& x) { return a.v * b.h[p] + x; });
    else if (b.order == 1) pairs([&](int p, const Interval& x) { return a.h[p] * b.v + x; });
    else pairs([&](int p, const Interval& x) { return a.h[p] * b.v + a.v * b.h[p] + x; });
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
    r.mask = a.mask;
    int idx[K];
    const int n = bits(r.mask, idx);
    for (int i = 0; i < n; ++i) r.g[idx[i]] = a.g[idx[i]] * c;
    if (r.order == 2)
      for (int i = 0; i < n; ++i) {
        const int row = row_start(idx[i]);
        for (int j = i; j < n; ++j) r.h[row + idx[j]] = a.h[row + idx[j]] * c;
      }
    return r;
  }
  /// f(a) given f(a.v), f'(a.v) and f''(a.v) enclosed over a's value: (f o a)_k = f' a_k,
  /// (f o a)_kl = f' a_kl + f'' a_k a_l.
  static SecondOrder apply(const SecondOrder& a, const Interval& f, const Interval& d1, const Interval& d2) {
    SecondOrder r;
    r.v = f;
    if (a.order == 0) return r;
    r.order = 2;
    r.mask = a.mask;
    int idx[K];
    const int n = bits(r.mask, idx);
    for (int i = 0; i < n; ++i) r.g[idx[i]] = d1 * a.g[idx[i]];
    for (int i = 0; i < n; ++i) {
      const int k = idx[i], row = row_start(k);
      const Interval dk = d2 * a.g[k];
      for (int j = i; j < n; ++j) {
        const int p = row + idx[j];
        r.h[p] = a.order == 2 ? d1 * a.h[p] + dk * a.g[idx[j]] : dk * a.g[idx[j]];
      }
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
