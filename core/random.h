#pragma once
/// \file random.h
/// Seeded random numbers that do not depend on the number of threads: every item i draws from
/// its own stream, seeded by mixing (seed, stream, i) with SplitMix64.

#include <cstdint>
#include <random>

namespace rfeps {

using Rng = std::mt19937_64;

/// SplitMix64 finalizer: a good 64-bit mix.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// A seed for item `i` of stream `stream` under the user's `seed`.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t i = 0) {
  return splitmix64(splitmix64(splitmix64(seed) ^ stream) ^ i);
}

/// Small fast generator for per-item streams (SplitMix64 as a generator), usable with <random>.
class SplitMix64 {
 public:
  using result_type = std::uint64_t;
  explicit SplitMix64(std::uint64_t s) : state_(s) {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type(0); }
  result_type operator()() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform double in [0,1).
  double uniform() { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

}  // namespace rfeps
