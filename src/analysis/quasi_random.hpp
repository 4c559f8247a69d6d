#pragma once
// A scrambled Halton sequence in [0,1)^d: coordinate j is the radical inverse of the index
// in the j-th prime base with a random permutation of the digits at every digit position
// (seeded, so the same seed gives the same points). The scrambling removes the
// correlations between the higher bases that plain Halton shows beyond ~10 dimensions.
// Randomness comes from std::mt19937_64 only (its output is fixed by the standard).
#include <cstdint>
#include <vector>

namespace cdcsynth {

class ScrambledHalton {
 public:
  ScrambledHalton(int dimension, std::uint64_t seed);
  int dimension() const { return dimension_; }
  /// Point `index` (0, 1, 2, ...) into out[0..dimension).
  void point(std::uint64_t index, double* out) const;

 private:
  static constexpr int kDigits = 24;
  int dimension_;
  std::vector<int> base_;
  std::vector<std::vector<std::uint16_t>> perm_;  // [dim * kDigits + position][digit]
};

}  // namespace cdcsynth
