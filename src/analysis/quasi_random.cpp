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
  perm_.resize(static_cast<size_t>(dimension) * kDigits);
  for (int j = 0; j < dimension; ++j)
    for (int pos = 0; pos < kDigits; ++pos) {
      std::vector<std::uint16_t>& p = perm_[j * kDigits + pos];
      const int b = base_[j];
      p.resize(b);
      for (int i = 0; i < b; ++i) p[i] = static_cast<std::uint16_t>(i);
      // Fisher-Yates with the raw 64-bit output (no implementation-defined distributions).
      for (int i = b - 1; i > 0; --i) std::swap(p[i], p[rng() % static_cast<std::uint64_t>(i + 1)]);
    }
}

void ScrambledHalton::point(std::uint64_t index, double* out) const {
  for (int j = 0; j < dimension_; ++j) {
    const int b = base_[j];
    std::uint64_t k = index;
    double scale = 1.0 / b, value = 0.0;
    for (int pos = 0; pos < kDigits && scale > 1e-17; ++pos) {
      value += perm_[j * kDigits + pos][k % b] * scale;
      k /= b;
      scale /= b;
    }
    out[j] = value < 1.0 ? value : 0.9999999999999999;
  }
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
