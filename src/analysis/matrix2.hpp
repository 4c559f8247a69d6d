#pragma once
// A 2x2 real matrix with a closed-form exponential and spectral norm: the joint blocks
// [[0, 1], [-kp, -kv]] of A (7) for diagonal gains, evaluated millions of times by the
// supremum search of (8) and the impulse-response integrals.
#include <Eigen/Core>
#include <cmath>

namespace cdcsynth {

struct Matrix2 {
  double a, b, c, d;  // [[a, b], [c, d]]

  Matrix2 operator*(const Matrix2& o) const {
    return {a * o.a + b * o.c, a * o.b + b * o.d, c * o.a + d * o.c, c * o.b + d * o.d};
  }
  double det() const { return a * d - b * c; }
  /// sigma_max = sqrt((F + sqrt(F^2 - 4 det^2)) / 2), F the squared Frobenius norm.
  double spectral_norm() const {
    const double F = a * a + b * b + c * c + d * d, D = det();
    return std::sqrt(0.5 * (F + std::sqrt(std::max(0.0, F * F - 4 * D * D))));
  }
  /// e^{Mt} = e^{st} [C(t) I + S(t) (M - s I)], s = tr/2, q^2 = s^2 - det (Cayley-Hamilton).
  Matrix2 exp(double t) const {
    const double s = 0.5 * (a + d), q2 = 0.25 * (a - d) * (a - d) + b * c;
    double C, S;
    if (std::fabs(q2) * t * t < 1e-8) {  // (near-)repeated eigenvalue: series of cosh, sinh/q
      C = 1 + 0.5 * q2 * t * t;
      S = t * (1 + q2 * t * t / 6);
    } else if (q2 > 0) {
      const double q = std::sqrt(q2);
      C = std::cosh(q * t), S = std::sinh(q * t) / q;
    } else {
      const double w = std::sqrt(-q2);
      C = std::cos(w * t), S = std::sin(w * t) / w;
    }
    const double es = std::exp(s * t);
    return {es * (C + S * (a - s)), es * S * b, es * S * c, es * (C + S * (d - s))};
  }
  Eigen::Matrix2d eigen() const {
    Eigen::Matrix2d m;
    m << a, b, c, d;
    return m;
  }
};

}  // namespace cdcsynth
