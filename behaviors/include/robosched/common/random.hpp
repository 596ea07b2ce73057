#pragma once
/// @file random.hpp
/// The project's seeded random numbers, the same on every platform and standard library.
///
/// Two engines whose output sequences are fixed by their definitions: std::mt19937_64 (the C++
/// standard specifies its sequence; Random) and the splitmix64 sequence (SplitMixRandom, the
/// sweeps and the fuzz mutation loop). On top of either, the transforms below are ours: the
/// std::*_distribution classes are implementation-defined and never used. DeriveSeed makes
/// per-point / per-stream seeds from a base seed.

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

namespace robosched {

/// The golden-ratio increment of splitmix64 (2^64 / phi, odd).
inline constexpr std::uint64_t kSplitMix64Gamma = 0x9e3779b97f4a7c15ULL;

/// One step of splitmix64 (Steele, Lea & Flood 2014, as in Vigna's reference splitmix64.c):
/// adds the increment, then mixes (two xor-shift-multiplies and a final xor-shift).
constexpr std::uint64_t SplitMix64(std::uint64_t x) {
  x += kSplitMix64Gamma;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The seed of stream `stream` under `base_seed`: SplitMix64(SplitMix64(base_seed) ^ stream).
/// The same pair always gives the same seed; neighbouring streams get unrelated seeds.
constexpr std::uint64_t DeriveSeed(std::uint64_t base_seed, std::uint64_t stream) {
  return SplitMix64(SplitMix64(base_seed) ^ stream);
}

/// The splitmix64 sequence as a uniform random bit generator: output k (k = 0, 1, ...) is
/// SplitMix64(seed + k * kSplitMix64Gamma), the reference implementation's next().
class SplitMix64Engine {
 public:
  using result_type = std::uint64_t;
  explicit constexpr SplitMix64Engine(std::uint64_t seed) : state_(seed) {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  constexpr result_type operator()() {
    const result_type out = SplitMix64(state_);
    state_ += kSplitMix64Gamma;
    return out;
  }

 private:
  std::uint64_t state_;
};

/// Portable variates from a 64-bit engine seeded with one number. A copyable value; not for
/// cryptography.
template <class Engine>
class BasicRandom {
 public:
  explicit BasicRandom(std::uint64_t seed) : engine_(seed) {}

  /// The engine's next 64 bits.
  std::uint64_t Next() { return engine_(); }

  /// Uniform in [0, 1): the top 53 bits times 2^-53 (every value exact in a double).
  double Uniform01() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  /// Uniform in [a, b): a + (b - a) * Uniform01().
  double Uniform(double a, double b) { return a + (b - a) * Uniform01(); }

  /// Uniform integer in [lo, hi] (inclusive; lo <= hi), without bias: Lemire's multiply-shift
  /// on the top 32 bits ("Fast random integer generation in an interval", 2019), i.e.
  /// (x * span) >> 32 for x = Next() >> 32, redrawing x while the low 32 bits of x * span fall
  /// below (2^32 - span) mod span. One draw except with probability below span / 2^32.
  int UniformInt(int lo, int hi) {
    const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo) + 1;
    constexpr std::uint64_t kLow32 = 0xffffffffULL;
    std::uint64_t m = (Next() >> 32) * span;
    if ((m & kLow32) < span) {
      const std::uint64_t threshold = ((std::uint64_t{1} << 32) - span) % span;
      while ((m & kLow32) < threshold) m = (Next() >> 32) * span;
    }
    return static_cast<int>(lo + static_cast<std::int64_t>(m >> 32));
  }

  /// Next() % n for n >= 1. Biased toward small values by less than n / 2^64 (nothing a
  /// test can see for small n); the fake robot's random faults and the fuzz mutation loop are
  /// defined by it. Prefer UniformInt in new code.
  std::uint64_t BelowByModulo(std::uint64_t n) { return Next() % n; }

  /// True with probability p: Uniform01() < p.
  bool Chance(double p) { return Uniform01() < p; }

  /// Standard normal by the Box-Muller transform: u1 = 1 - Uniform01() (in (0, 1]),
  /// u2 = Uniform01(), r = sqrt(-2 ln u1), a = 2 pi u2; returns r cos a and keeps r sin a for
  /// the next call.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform01();
    const double u2 = Uniform01();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

  /// Exponential with rate `rate` (mean 1 / rate) by inversion: -log1p(-Uniform01()) / rate.
  double Exponential(double rate) { return -std::log1p(-Uniform01()) / rate; }

 private:
  Engine engine_;
  bool has_spare_ = false;  ///< Normal() has r sin a in spare_.
  double spare_ = 0.0;
};

/// The project's random source: std::mt19937_64 (sequence fixed by the standard) with the
/// transforms of BasicRandom.
using Random = BasicRandom<std::mt19937_64>;
/// The same transforms on the splitmix64 sequence (sweep points, fuzz mutations).
using SplitMixRandom = BasicRandom<SplitMix64Engine>;

}  // namespace robosched
