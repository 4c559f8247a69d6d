#pragma once
// A scrambled Halton sequence in [0,1)^d: coordinate j is the radical inverse of the index
// in the j-th prime base with a random permutation of the digits at every digit position
// (seeded, so the same seed gives the same points). The scrambling removes the
// correlations between the higher bases that plain Halton shows beyond ~10 dimensions.
// Randomness comes from std::mt19937_64 only (its output is fixed by the standard).
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "objective.hpp"

namespace cdcsynth {

class ScrambledHalton {
 public:
  ScrambledHalton(int dimension, std::uint64_t seed);
  int dimension() const { return dimension_; }
  /// Point `index` (0, 1, 2, ...) into out[0..dimension).
  void point(std::uint64_t index, double* out) const;

 private:
  static constexpr int kDigits = 24;
  template <typename Index>
  void point_with(Index index, double* out) const;
  int dimension_;
  std::vector<int> base_;
  // Flat tables (the sampling's hot loop reads them): the permutation of digit position
  // `pos` of coordinate j starts at perm_[offset_[j * kDigits + pos]]; scale_ holds the
  // weights 1/b, 1/b^2, ... of coordinate j's digits (computed once, by the same repeated
  // division as before, so the points are bit for bit the same), digits_[j] how many count.
  std::vector<std::uint16_t> perm_;
  std::vector<std::size_t> offset_;
  std::vector<double> scale_;  // [j * kDigits + pos]
  std::vector<int> digits_;
};

struct SampledMaximum {
  std::vector<double> values;  // the value at point j + 1 of the sequence, j = 0..count-1
  double best = -1;            // the largest value (-1: none was a number)
  long best_index = 0;         // the first j that reached it
  std::vector<std::pair<long, double>> checkpoints;  // (points, best so far) at 100, 200, 400, ... and at the end
};

/// f at the points 1..count of `sequence` (point 0 of the Halton sequence is the cube's corner).
SampledMaximum sample_maximum(CubeObjective& f, const ScrambledHalton& sequence, long count);

}  // namespace cdcsynth
