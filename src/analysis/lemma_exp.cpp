// Built with -ffp-contract=off, like every file that uses interval.hpp.
#include "lemma_exp.hpp"

#include <cmath>

#include "cdcsynth/dynamics/interval.hpp"
#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

double enclose_block_exp(const Matrix2& M, double dt, Matrix2& mid) {
  using I = Interval;
  const I X[4] = {I(M.a) * I(dt), I(M.b) * I(dt), I(M.c) * I(dt), I(M.d) * I(dt)};
  // x >= ||M dt||_inf (the largest absolute row sum), rounded up.
  const double x = std::max((abs(X[0]) + abs(X[1])).hi, (abs(X[2]) + abs(X[3])).hi);
  if (!(x <= 0.5)) throw NumericalError("lemma integrals: the step e^{A dt} has ||A dt|| > 1/2");
  constexpr int J = 12;
  I sum[4] = {I(1.0), I(0.0), I(0.0), I(1.0)}, term[4] = {I(1.0), I(0.0), I(0.0), I(1.0)};
  for (int j = 1; j <= J; ++j) {
    const I t0 = (term[0] * X[0] + term[1] * X[2]) / I(j), t1 = (term[0] * X[1] + term[1] * X[3]) / I(j);
    const I t2 = (term[2] * X[0] + term[3] * X[2]) / I(j), t3 = (term[2] * X[1] + term[3] * X[3]) / I(j);
    term[0] = t0, term[1] = t1, term[2] = t2, term[3] = t3;
    for (int e = 0; e < 4; ++e) sum[e] += term[e];
  }
  // Remainder: sum_{j > J} x^j / j! <= x^{J+1}/(J+1)! * 1/(1 - x/(J+2)) bounds every entry.
  I r = I(1.0);
  for (int j = 1; j <= J + 1; ++j) r = r * I(x) / I(j);
  r = r / (I(1.0) - I(x) / I(J + 2));
  I rad2(0.0);
  double* out[4] = {&mid.a, &mid.b, &mid.c, &mid.d};
  for (int e = 0; e < 4; ++e) {
    const I enclosure = sum[e] + I(-r.hi, r.hi);  // outward-rounded
    *out[e] = enclosure.mid();
    // |exact - mid| <= max(hi - mid, mid - lo), rounded up.
    const double rad = std::max((I(enclosure.hi) - I(*out[e])).hi, (I(*out[e]) - I(enclosure.lo)).hi);
    rad2 += sqr(I(rad));
  }
  return sqrt(rad2).hi;
}

}  // namespace cdcsynth
