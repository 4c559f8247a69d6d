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
#include "cdcsynth/dynamics/interval_array.hpp"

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
  // g[k], h[p]: an Interval (const) or a reference to one; stored as arrays of lower and upper
  // ends (interval_array.hpp), so the loops below vectorise.
  IntervalArray<K> g;
  IntervalArray<kPairs> h;
  // What is known to be zero, for the products' fast paths: 0 a constant (g and h zero),
  // 1 affine (h zero), 2 neither. g and h always hold their values (zeros included); code
  // that writes them directly sets 2 and `mask` = kFull.
  unsigned char order = 0;
  // The variables the value may depend on: g_k is exactly 0 for k not in mask, and h_kl for k
  // or l not in it (an arm's links depend on a few of the variables each: its own joint,
  // parameters, and t). Operations compute the rows k of the mask's bits only, each row over
  // every l >= k (contiguous, so it vectorises) with the entries of l outside the mask set to
  // exactly 0; every object starts with all entries exactly 0.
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
  /// pair(k, l) for k <= l: row_start(k) + l.
  static constexpr int row_start(int k) { return k * K - k * (k - 1) / 2 - k; }
  /// The loops below compute every entry of a row (contiguous, so they vectorise); this sets
  /// those outside r.mask back to exactly 0 (the outward step makes 0 * x a tiny interval).
  /// Rows outside the mask are never written.
  static void clear_outside(SecondOrder& r) {
    const Mask out = ~r.mask & kFull;
    for (Mask o = out; o; o &= o - 1) {
      const int l = __builtin_ctz(o);
      r.g.lo[l] = 0.0, r.g.hi[l] = 0.0;
    }
    if (r.order != 2 || !out) return;
    for (Mask rows = r.mask; rows; rows &= rows - 1) {
      const int k = __builtin_ctz(rows), row = row_start(k);
      for (Mask o = out & ~((Mask(2) << k) - 1); o; o &= o - 1) {
        const int l = __builtin_ctz(o);
        r.h.lo[row + l] = 0.0, r.h.hi[row + l] = 0.0;
      }
    }
  }

  // In place: elementwise reads and writes each entry at its own index only (no temporary).
  SecondOrder& operator+=(const SecondOrder& o) { return accumulate(o, interval_detail::add, v + o.v); }
  SecondOrder& operator-=(const SecondOrder& o) { return accumulate(o, interval_detail::sub, v - o.v); }
  template <class Op>
  SecondOrder& accumulate(const SecondOrder& o, Op op, const Interval& value) {
    v = value;
    order = std::max(order, o.order);
    if (order == 0) return *this;
    mask |= o.mask;
    elementwise(*this, o, *this, op);
    return *this;
  }
  SecondOrder& operator*=(const SecondOrder& o) { return *this = *this * o; }
  SecondOrder& operator/=(const SecondOrder& o) { return *this = *this / o; }

  /// r's entries from an elementwise kernel op(a_lo, a_hi, b_lo, b_hi, &lo, &hi) of a and b
  /// (r.order and r.mask set; h only when r.order is 2).
  template <class Op>
  static void elementwise(const SecondOrder& a, const SecondOrder& b, SecondOrder& r, Op op) {
    const Mask m = r.mask;
    for (int k = 0; k < K; ++k) {
      double l, u;
      op(a.g.lo[k], a.g.hi[k], b.g.lo[k], b.g.hi[k], l, u);
      r.g.lo[k] = l;
      r.g.hi[k] = u;
    }
    if (r.order == 2)
      for (Mask rows = m; rows; rows &= rows - 1) {
        const int k = __builtin_ctz(rows), row = row_start(k);
        for (int l = k; l < K; ++l) {
          double lo, hi;
          op(a.h.lo[row + l], a.h.hi[row + l], b.h.lo[row + l], b.h.hi[row + l], lo, hi);
          r.h.lo[row + l] = lo;
          r.h.hi[row + l] = hi;
        }
      }
    clear_outside(r);
  }

  friend SecondOrder operator+(const SecondOrder& a, const SecondOrder& b) {
    SecondOrder r;
    r.v = a.v + b.v;
    r.order = std::max(a.order, b.order);
    if (r.order == 0) return r;
    r.mask = a.mask | b.mask;
    elementwise(a, b, r, interval_detail::add);
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a, const SecondOrder& b) {
    SecondOrder r;
    r.v = a.v - b.v;
    r.order = std::max(a.order, b.order);
    if (r.order == 0) return r;
    r.mask = a.mask | b.mask;
    elementwise(a, b, r, interval_detail::sub);
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a) {
    SecondOrder r;
    r.v = -a.v;
    r.order = a.order;
    if (r.order == 0) return r;
    r.mask = a.mask;
    elementwise(a, a, r, [](double al, double ah, double, double, double& l, double& h) { l = -ah, h = -al; });
    return r;
  }
  // (ab)_kl = a_kl b + a b_kl + a_k b_l + a_l b_k
  friend SecondOrder operator*(const SecondOrder& a, const SecondOrder& b) {
    if (a.order == 0) return scaled(b, a.v);
    if (b.order == 0) return scaled(a, b.v);
    using interval_detail::add;
    using interval_detail::mul;
    SecondOrder r;
    r.v = a.v * b.v;
    r.order = 2;
    r.mask = a.mask | b.mask;
    const Mask m = r.mask;
    for (int k = 0; k < K; ++k) {
      double l1, h1, l2, h2, l, u;
      mul(a.g.lo[k], a.g.hi[k], b.v.lo, b.v.hi, l1, h1);
      mul(a.v.lo, a.v.hi, b.g.lo[k], b.g.hi[k], l2, h2);
      add(l1, h1, l2, h2, l, u);
      r.g.lo[k] = l;
      r.g.hi[k] = u;
    }
    // term(p, x_lo, x_hi, &lo, &hi): the pair's entry from x = a_k b_l + a_l b_k
    auto pairs = [&](auto term) {
      for (Mask rows = m; rows; rows &= rows - 1) {
        const int k = __builtin_ctz(rows), row = row_start(k);
        const double akl = a.g.lo[k], akh = a.g.hi[k], bkl = b.g.lo[k], bkh = b.g.hi[k];
        for (int l = k; l < K; ++l) {
          const int p = row + l;
          double l1, h1, l2, h2, xl, xh, lo, hi;
          mul(akl, akh, b.g.lo[l], b.g.hi[l], l1, h1);
          mul(a.g.lo[l], a.g.hi[l], bkl, bkh, l2, h2);
          add(l1, h1, l2, h2, xl, xh);
          term(p, xl, xh, lo, hi);
          r.h.lo[p] = lo;
          r.h.hi[p] = hi;
        }
      }
    };
    if (a.order == 1 && b.order == 1) {
      pairs([&](int, double xl, double xh, double& lo, double& hi) { lo = xl, hi = xh; });
    } else if (a.order == 1) {
      pairs([&](int p, double xl, double xh, double& lo, double& hi) {  // a.v b_kl + x
        double l1, h1;
        mul(a.v.lo, a.v.hi, b.h.lo[p], b.h.hi[p], l1, h1);
        add(l1, h1, xl, xh, lo, hi);
      });
    } else if (b.order == 1) {
      pairs([&](int p, double xl, double xh, double& lo, double& hi) {  // a_kl b.v + x
        double l1, h1;
        mul(a.h.lo[p], a.h.hi[p], b.v.lo, b.v.hi, l1, h1);
        add(l1, h1, xl, xh, lo, hi);
      });
    } else {
      pairs([&](int p, double xl, double xh, double& lo, double& hi) {  // a_kl b.v + a.v b_kl + x
        double l1, h1, l2, h2, l3, h3;
        mul(a.h.lo[p], a.h.hi[p], b.v.lo, b.v.hi, l1, h1);
        mul(a.v.lo, a.v.hi, b.h.lo[p], b.h.hi[p], l2, h2);
        add(l1, h1, l2, h2, l3, h3);
        add(l3, h3, xl, xh, lo, hi);
      });
    }
    clear_outside(r);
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
    elementwise(a, a, r, [&c](double al, double ah, double, double, double& l, double& h) {
      interval_detail::mul(al, ah, c.lo, c.hi, l, h);
    });
    return r;
  }
  /// f(a) given f(a.v), f'(a.v) and f''(a.v) enclosed over a's value: (f o a)_k = f' a_k,
  /// (f o a)_kl = f' a_kl + f'' a_k a_l.
  static SecondOrder apply(const SecondOrder& a, const Interval& f, const Interval& d1, const Interval& d2) {
    using interval_detail::add;
    using interval_detail::mul;
    SecondOrder r;
    r.v = f;
    if (a.order == 0) return r;
    r.order = 2;
    r.mask = a.mask;
    const Mask m = r.mask;
    for (int k = 0; k < K; ++k) {
      double l, u;
      mul(d1.lo, d1.hi, a.g.lo[k], a.g.hi[k], l, u);
      r.g.lo[k] = l;
      r.g.hi[k] = u;
    }
    const bool second = a.order == 2;
    for (Mask rows = m; rows; rows &= rows - 1) {
      const int k = __builtin_ctz(rows), row = row_start(k);
      double dkl, dkh;  // d2 a_k
      mul(d2.lo, d2.hi, a.g.lo[k], a.g.hi[k], dkl, dkh);
      for (int l = k; l < K; ++l) {
        const int p = row + l;
        double l1, h1, lo, hi;
        mul(dkl, dkh, a.g.lo[l], a.g.hi[l], l1, h1);
        if (second) {
          double l2, h2;
          mul(d1.lo, d1.hi, a.h.lo[p], a.h.hi[p], l2, h2);
          add(l2, h2, l1, h1, lo, hi);
        } else {
          lo = l1, hi = h1;
        }
        r.h.lo[p] = lo;
        r.h.hi[p] = hi;
      }
    }
    clear_outside(r);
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
