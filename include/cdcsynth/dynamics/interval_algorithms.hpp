#pragma once
// The rigid-body algorithms on interval scalars (enclosures over a box of q, v and model
// numbers), instantiated in src/dynamics/interval_algorithms.cpp, and an interval Cholesky
// factorisation for an enclosure of D^-1: when every pivot's lower end is positive, every
// symmetric matrix in the interval matrix is positive definite and the substitutions
// enclose D^-1 b for every such D.
#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/dynamics/first_order.hpp"
#include "cdcsynth/dynamics/interval.hpp"
#include "cdcsynth/dynamics/second_order.hpp"

namespace cdcsynth {

/// Gradient sizes the first-order form is instantiated for (the bound's free variables; 56
/// covers a 7-joint arm with mass, length, inertia and armature errors: 1 + 3*7 + 28 + 1 = 51).
constexpr int kFirstOrderSizes[] = {16, 24, 48, 56};

#define CDCSYNTH_INTERVAL_EXTERN(S)                                                          \
  extern template const VecNT<S>& rnea(const ModelTpl<S>&, DataTpl<S>&, const VecNT<S>&,   \
                                       const VecNT<S>&, const VecNT<S>&);                   \
  extern template const VecNT<S>& bias_torque(const ModelTpl<S>&, DataTpl<S>&,              \
                                              const VecNT<S>&, const VecNT<S>&);            \
  extern template const MatNT<S>& mass_matrix(const ModelTpl<S>&, DataTpl<S>&, const VecNT<S>&);
CDCSYNTH_INTERVAL_EXTERN(Interval)
CDCSYNTH_INTERVAL_EXTERN(FirstOrder<16>)
CDCSYNTH_INTERVAL_EXTERN(FirstOrder<24>)
CDCSYNTH_INTERVAL_EXTERN(FirstOrder<48>)
CDCSYNTH_INTERVAL_EXTERN(FirstOrder<56>)
CDCSYNTH_INTERVAL_EXTERN(SecondOrder<13>)
#undef CDCSYNTH_INTERVAL_EXTERN

/// The interval lower end of a scalar (the value's, for a first-order form).
inline double lower_end(const Interval& x) { return x.lo; }
template <int K>
double lower_end(const FirstOrder<K>& x) { return x.v.lo; }
template <int K>
double lower_end(const SecondOrder<K>& x) { return x.v.lo; }
inline Interval square(const Interval& x) { return sqr(x); }
template <int K>
SecondOrder<K> square(const SecondOrder<K>& x) {
  return SecondOrder<K>::apply(x, sqr(x.v), Interval(2.0) * x.v, Interval(2.0));
}
template <int K>
FirstOrder<K> square(const FirstOrder<K>& x) {
  return FirstOrder<K>::gradient_scaled(x, sqr(x.v), Interval(2.0) * x.v);
}

/// Interval Cholesky D = L L^T into the lower triangle of L. False when a pivot is not
/// certainly positive (D is then not proven positive definite on the box).
template <class S>
bool interval_cholesky(const MatNT<S>& D, MatNT<S>& L) {
  const int n = static_cast<int>(D.rows());
  L.resize(n, n);
  for (int j = 0; j < n; ++j) {
    S d = D(j, j);
    for (int k = 0; k < j; ++k) d -= square(L(j, k));
    if (!(lower_end(d) > 0.0)) return false;
    L(j, j) = sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      S x = D(i, j);
      for (int k = 0; k < j; ++k) x -= L(i, k) * L(j, k);
      L(i, j) = x / L(j, j);
    }
  }
  return true;
}

/// b <- (L L^T)^-1 b for a factor from interval_cholesky.
template <class S, class Vec>
void interval_cholesky_solve(const MatNT<S>& L, Vec& b) {
  const int n = static_cast<int>(L.rows());
  for (int i = 0; i < n; ++i) {
    S x = b[i];
    for (int k = 0; k < i; ++k) x -= L(i, k) * b[k];
    b[i] = x / L(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    S x = b[i];
    for (int k = i + 1; k < n; ++k) x -= L(k, i) * b[k];
    b[i] = x / L(i, i);
  }
}

}  // namespace cdcsynth
