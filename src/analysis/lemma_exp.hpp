#pragma once
// A proven enclosure of e^{M dt} for a 2x2 block of A (7): the lemma integrals
// (lemma.cpp, impulse_norms) propagate e^{A tau} by this step and bound the rounding of
// every step, so they need the step's exact value to within a known radius.
#include "matrix2.hpp"

namespace cdcsynth {

/// e^{M dt} = mid + R with |R| <= rad entrywise, from the Taylor series to order 12
/// evaluated in outward-rounded interval arithmetic (interval.hpp) plus the remainder
/// bound x^13/13! / (1 - x/14), x = ||M dt||_inf >= every |(M dt)^j entry|^(1/j). Returns
/// the Frobenius norm of rad, rounded up. Requires ||M dt||_inf <= 1/2 (throws
/// NumericalError otherwise: the caller chose dt too large).
double enclose_block_exp(const Matrix2& M, double dt, Matrix2& mid);

}  // namespace cdcsynth
