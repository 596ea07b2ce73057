// The pending-event set: total order by (time, scheduling sequence); SimTime arithmetic.

#include "robosched/sim/event_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "../support/test_support.hpp"
#include "robosched/common/random.hpp"

namespace robosched {
namespace {

TEST(EventQueue, EqualTimesComeOutInSchedulingOrder) {
  EventQueue<int> q;
  const SimTime t = SimTime::Seconds(1);
  for (int i = 0; i < 20; ++i) q.Push(t, i);
  q.Push(SimTime::Zero(), -1);
  ASSERT_EQ(q.size(), 21u);
  EXPECT_EQ(q.Pop().payload, -1);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(q.Pop().payload, i);
  EXPECT_TRUE(q.empty());
}

TEST(EventQueue, MatchesAStableSortOfRandomEvents) {
  Random rng(7);
  for (int round = 0; round < 20; ++round) {
    EventQueue<int> q;
    std::vector<std::pair<std::int64_t, int>> ref;
    const int n = rng.UniformInt(1, 300);
    for (int i = 0; i < n; ++i) {
      const std::int64_t t = rng.UniformInt(0, 15);  // many ties
      q.Push(SimTime::Nanoseconds(t), i);
      ref.emplace_back(t, i);
      // Interleave pops with pushes, as the engine does.
      if (rng.Chance(0.2) && !q.empty()) {
        const auto it = std::min_element(ref.begin(), ref.end());
        const auto e = q.Pop();
        EXPECT_EQ(e.time.ns(), it->first);
        EXPECT_EQ(e.payload, it->second);
        ref.erase(it);
      }
    }
    std::stable_sort(ref.begin(), ref.end());
    for (const auto& [t, id] : ref) {
      ASSERT_FALSE(q.empty());
      const auto e = q.Pop();
      EXPECT_EQ(e.time.ns(), t);
      EXPECT_EQ(e.payload, id);
    }
    EXPECT_TRUE(q.empty());
  }
}

TEST(EventQueue, SequenceNumbersIncrease) {
  EventQueue<int> q;
  EXPECT_EQ(q.Push(SimTime::Seconds(5), 0), 0u);
  EXPECT_EQ(q.Push(SimTime::Seconds(1), 1), 1u);
  EXPECT_EQ(q.Top().payload, 1);
  EXPECT_EQ(q.Top().sequence, 1u);
}

TEST(SimTime, RoundsToNanosecondsAndFormatsExactly) {
  EXPECT_EQ(SimTime::Seconds(1.5).ns(), 1'500'000'000);
  EXPECT_EQ(SimTime::Seconds(0.1).ns(), 100'000'000);
  EXPECT_EQ(SimTime::Seconds(2.5e-9).ns(), 3);  // ties away from zero
  EXPECT_EQ(FormatSeconds(SimTime::Seconds(12.5)), "12.500000000");
  EXPECT_EQ(FormatSeconds(SimTime::Nanoseconds(1)), "0.000000001");
  EXPECT_EQ(FormatSeconds(SimTime::Nanoseconds(-1'500'000'000)), "-1.500000000");
  EXPECT_EQ(FormatSeconds(SimTime::Max()), "9223372036.854775807");
  EXPECT_EQ(FormatSeconds(SimTime::Nanoseconds(INT64_MIN)), "-9223372036.854775808");
  EXPECT_EQ((SimTime::Seconds(3) - SimTime::Seconds(1)).ns(), 2'000'000'000);
  EXPECT_LT(SimTime::Seconds(1), SimTime::Seconds(2));
}

}  // namespace
}  // namespace robosched
