// The shared random source (robosched/common/random.hpp): its engines against their reference
// sequences, and each transform against its documented formula.
#include "robosched/common/random.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace robosched {
namespace {

// An engine that plays back the outputs in g_script (to reach the transforms' edge cases).
std::vector<std::uint64_t> g_script;
std::size_t g_draws = 0;

struct ScriptedEngine {
  using result_type = std::uint64_t;
  explicit ScriptedEngine(std::uint64_t /*seed*/) { g_draws = 0; }
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return g_script.at(g_draws++); }
};
using Scripted = BasicRandom<ScriptedEngine>;

TEST(Random, Mt19937_64IsTheStandardSequence) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64 (seed 5489).
  Random r(5489);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = r.Next();
  EXPECT_EQ(x, 9981545732273789042ULL);
}

TEST(Random, SplitMix64IsTheReferenceSequence) {
  // splitmix64.c seeded with 0: its first outputs.
  SplitMixRandom r(0);
  EXPECT_EQ(r.Next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(r.Next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(r.Next(), 0x06c45d188009454fULL);
  // One step of the mixing function is the first output of the sequence seeded with its input.
  for (std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xffffffffffffffffULL}) {
    EXPECT_EQ(SplitMix64(seed), SplitMix64Engine(seed)());
  }
  static_assert(SplitMix64(0) == 0xe220a8397b1dcdafULL, "usable at compile time");
}

TEST(Random, DeriveSeedIsSplitMixOfSplitMixXorStream) {
  EXPECT_EQ(DeriveSeed(1, 2), SplitMix64(SplitMix64(1) ^ 2));
  // The same values from an independent splitmix64 implementation.
  EXPECT_EQ(DeriveSeed(1, 2), 0xbcd9dbb49673066bULL);
  EXPECT_EQ(DeriveSeed(20240611, 3), 0x2b419468dd526516ULL);
  EXPECT_NE(DeriveSeed(1, 2), DeriveSeed(1, 3));
  EXPECT_NE(DeriveSeed(1, 2), DeriveSeed(2, 2));
}

TEST(Random, Uniform01IsTheTop53BitsTimesTwoToMinus53) {
  Random r(1);
  std::mt19937_64 engine(1);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(r.Uniform01(), static_cast<double>(engine() >> 11) * 0x1.0p-53);
  }
  // The edges: no bits set gives 0, all 64 bits set the largest double below 1.
  g_script = {0, ~0ULL, 0x7ffULL};
  Scripted s(0);
  EXPECT_EQ(s.Uniform01(), 0.0);
  EXPECT_EQ(s.Uniform01(), std::nextafter(1.0, 0.0));
  EXPECT_EQ(s.Uniform01(), 0.0);  // the low 11 bits do not count
}

TEST(Random, UniformIsAffineInUniform01) {
  Random r(3), twin(3);
  for (int i = 0; i < 100; ++i) {
    const double u = twin.Uniform01();
    const double x = r.Uniform(-2.0, 5.0);
    EXPECT_EQ(x, -2.0 + 7.0 * u);
    EXPECT_GE(x, -2.0);
    EXPECT_LT(x, 5.0);
  }
}

TEST(Random, UniformIntIsMultiplyShiftOfTheTop32Bits) {
  // Without a redraw (nearly always) the value is lo + ((x >> 32) * span) >> 32.
  Random r(7), twin(7);
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = twin.Next() >> 32;
    EXPECT_EQ(r.UniformInt(-3, 9), -3 + static_cast<int>((x * 13) >> 32));
  }
  EXPECT_EQ(r.UniformInt(5, 5), 5);
  // The full int range (span 2^32, nothing redrawn): the top 32 bits, offset by INT_MIN.
  constexpr int kMin = std::numeric_limits<int>::min(), kMax = std::numeric_limits<int>::max();
  g_script = {0, ~0ULL, 0x8000000000000000ULL};
  Scripted s(0);
  EXPECT_EQ(s.UniformInt(kMin, kMax), kMin);
  EXPECT_EQ(s.UniformInt(kMin, kMax), kMax);
  EXPECT_EQ(s.UniformInt(kMin, kMax), 0);
  EXPECT_EQ(g_draws, 3u);
}

TEST(Random, UniformIntRedrawsTheBiasedLowBand) {
  // span 3: threshold (2^32 - 3) mod 3 = 1. x = 0 gives x * 3 = 0, whose low 32 bits are
  // below the threshold: redrawn. x = 1 gives 3 (not below span): accepted, value 0.
  g_script = {0, std::uint64_t{1} << 32};
  Scripted s(0);
  EXPECT_EQ(s.UniformInt(10, 12), 10);
  EXPECT_EQ(g_draws, 2u);
  // x = 2^32 - 1 gives the top value at once.
  g_script = {~0ULL};
  Scripted top(0);
  EXPECT_EQ(top.UniformInt(10, 12), 12);
  EXPECT_EQ(g_draws, 1u);
  // Every value of a small range turns up about equally often.
  Random r(11);
  std::array<int, 6> counts{};
  for (int i = 0; i < 60000; ++i) ++counts[static_cast<std::size_t>(r.UniformInt(0, 5))];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(Random, BelowByModuloIsNextModN) {
  SplitMixRandom r(9), twin(9);
  for (std::uint64_t n : {1ULL, 5ULL, 7ULL, 256ULL, 1000003ULL}) {
    for (int i = 0; i < 50; ++i) EXPECT_EQ(r.BelowByModulo(n), twin.Next() % n);
  }
}

TEST(Random, ChanceComparesUniform01) {
  Random r(13), twin(13);
  int hits = 0;
  for (int i = 0; i < 10000; ++i) {
    const bool hit = r.Chance(0.25);
    EXPECT_EQ(hit, twin.Uniform01() < 0.25);
    hits += hit;
  }
  EXPECT_NEAR(hits, 2500, 200);
}

TEST(Random, NormalIsBoxMullerWithBothVariates) {
  Random r(17), twin(17);
  for (int i = 0; i < 50; ++i) {
    const double u1 = 1.0 - twin.Uniform01(), u2 = twin.Uniform01();
    const double radius = std::sqrt(-2.0 * std::log(u1)), a = 2.0 * std::numbers::pi * u2;
    EXPECT_EQ(r.Normal(), radius * std::cos(a));
    EXPECT_EQ(r.Normal(), radius * std::sin(a));  // the spare: no new draw
  }
  // Mean 0, variance 1.
  double sum = 0.0, sq = 0.0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    const double z = r.Normal();
    sum += z;
    sq += z * z;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.03);
  EXPECT_NEAR(sq / kN, 1.0, 0.05);
  // u1 = 1 - 0 = 1 at the lowest draw: radius 0, finite.
  g_script = {0, 0};
  Scripted s(0);
  EXPECT_EQ(s.Normal(), 0.0);
}

TEST(Random, ExponentialIsInversionWithMeanOneOverRate) {
  SplitMixRandom r(42), twin(42);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double e = r.Exponential(0.5);
    EXPECT_EQ(e, -std::log1p(-twin.Uniform01()) / 0.5);
    ASSERT_GE(e, 0.0);
    sum += e;
  }
  EXPECT_NEAR(sum / 10000, 2.0, 0.1);
}

TEST(Random, CopiesContinueTheSameSequence) {
  Random a(99);
  a.Next();
  a.Normal();  // leaves a spare
  Random b = a;
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(a.Normal(), b.Normal());
    EXPECT_EQ(a.Next(), b.Next());
  }
}

}  // namespace
}  // namespace robosched
