#include "cdcsynth/model/limits.hpp"

#include <cmath>
#include <cstdio>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

long checked_count(double value, long max, const std::string& field, const std::string& what,
                   char rounding) {
  const double r = rounding == 'c' ? std::ceil(value) : rounding == 'r' ? std::round(value) : std::floor(value);
  // Compared as doubles first: a cast of an out-of-range double to long is undefined.
  if (!(r >= 0.0 && r <= static_cast<double>(max))) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", value);
    throw InputError(field, what + " would be " + buf + ", above the maximum " + std::to_string(max) +
                                " (docs/robustness.md lists every limit)");
  }
  return static_cast<long>(r);
}

void check_range(long v, long lo, long hi, const std::string& field) {
  if (v < lo || v > hi)
    throw InputError(field, "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                                std::to_string(v));
}

}  // namespace cdcsynth
