#pragma once
/// @file rng.hpp
/// A portable random source for tests (no robosched library needed).

#include <cstdint>
#include <random>

namespace robosched::testing {

/// A portable random source: mt19937_64 output is specified by the standard; the transforms
/// below are ours.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  std::uint64_t Next() { return gen_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double Unit() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  /// Uniform integer in [lo, hi] (inclusive) by multiply-shift of the top 32 bits.
  int Int(int lo, int hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>(((Next() >> 32) * span) >> 32);
  }
  bool Chance(double p) { return Unit() < p; }

 private:
  std::mt19937_64 gen_;
};

}  // namespace robosched::testing
