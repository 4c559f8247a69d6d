#include "quasi_random.hpp"

#include <algorithm>
#include <random>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {
namespace {

std::vector<int> first_primes(int count) {
  std::vector<int> primes;
  for (int c = 2; static_cast<int>(primes.size()) < count; ++c) {
    bool prime = true;
    for (int p : primes) {
      if (p * p > c) break;
      if (c % p == 0) { prime = false; break; }
    }
    if (prime) primes.push_back(c);
  }
  return primes;
}

}  // namespace

ScrambledHalton::ScrambledHalton(int dimension, std::uint64_t seed)
    : dimension_(dimension), base_(first_primes(dimension)) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 12345);
  offset_.resize(static_cast<size_t>(dimension) * kDigits);
  scale_.assign(static_cast<size_t>(dimension) * kDigits, 0.0);
  digits_.assign(dimension, 0);
  for (int j = 0; j < dimension; ++j) {
    const int b = base_[j];
    for (int pos = 0; pos < kDigits; ++pos) {
      offset_[j * kDigits + pos] = perm_.size();
      const size_t first = perm_.size();
      for (int i = 0; i < b; ++i) perm_.push_back(static_cast<std::uint16_t>(i));
      std::uint16_t* p = perm_.data() + first;
      // Fisher-Yates with the raw 64-bit output (no implementation-defined distributions).
      for (int i = b - 1; i > 0; --i) std::swap(p[i], p[rng() % static_cast<std::uint64_t>(i + 1)]);
    }
    // The digit weights and their count: digits while the weight exceeds 1e-17.
    double scale = 1.0 / b;
    for (int pos = 0; pos < kDigits && scale > 1e-17; ++pos) {
      scale_[j * kDigits + pos] = scale;
      digits_[j] = pos + 1;
      scale /= b;
    }
  }
}

template <typename Index>
void ScrambledHalton::point_with(Index index, double* out) const {
  for (int j = 0; j < dimension_; ++j) {
    const Index b = static_cast<Index>(base_[j]);
    const std::size_t* offset = offset_.data() + j * kDigits;
    const double* scale = scale_.data() + j * kDigits;
    Index k = index;
    double value = 0.0;
    for (int pos = 0; pos < digits_[j]; ++pos) {
      const Index q = k / b;
      value += perm_[offset[pos] + static_cast<std::size_t>(k - q * b)] * scale[pos];
      k = q;
    }
    out[j] = value < 1.0 ? value : 0.9999999999999999;
  }
}

void ScrambledHalton::point(std::uint64_t index, double* out) const {
  // 32-bit division where the index allows it (every sampling budget does): the digits are
  // the same, the division several times cheaper.
  if (index <= 0xFFFFFFFFull) point_with<std::uint32_t>(static_cast<std::uint32_t>(index), out);
  else point_with<std::uint64_t>(index, out);
}

SampledMaximum sample_maximum(CubeObjective& f, const ScrambledHalton& sequence, long count) {
  SampledMaximum out;
  out.values.resize(static_cast<size_t>(std::max(0L, count)));
  std::vector<double> u(sequence.dimension());
  long next_checkpoint = 100;
  for (long j = 0; j < count; ++j) {
    sequence.point(static_cast<std::uint64_t>(j + 1), u.data());
    const double v = f.value_at(u.data());
    out.values[j] = v;
    if (v > out.best) out.best = v, out.best_index = j;  // NaN never is
    if (j + 1 == next_checkpoint || j + 1 == count) {
      out.checkpoints.push_back({j + 1, out.best});
      next_checkpoint *= 2;
    }
  }
  return out;
}

}  // namespace cdcsynth
