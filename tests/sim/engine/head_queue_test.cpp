#include "robosched/sim/engine/head_queue.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <vector>

namespace robosched::engine {
namespace {

std::vector<int> Items(const HeadQueue<int>& q) { return {q.begin(), q.end()}; }

TEST(HeadQueue, TakesAtBothEndsAndDropsAtTheFrontInOrder) {
  HeadQueue<int> q;
  EXPECT_TRUE(q.empty());
  q.push_back(2);
  q.push_back(3);
  q.push_front(1);
  q.push_front(0);
  EXPECT_EQ(q.size(), 4u);
  EXPECT_EQ(q.front(), 0);
  EXPECT_EQ(q.back(), 3);
  EXPECT_EQ(Items(q), (std::vector<int>{0, 1, 2, 3}));
  q.pop_front();
  EXPECT_EQ(q.front(), 1);
  q.insert(q.begin() + 1, 7);  // before 2
  EXPECT_EQ(Items(q), (std::vector<int>{1, 7, 2, 3}));
  q.erase_if([](int v) { return v % 2 == 1; });  // the others keep their order
  EXPECT_EQ(Items(q), (std::vector<int>{2}));
  q.pop_front();
  EXPECT_TRUE(q.empty());
  q.push_back(5);
  EXPECT_EQ(Items(q), (std::vector<int>{5}));
  q.erase_if([](int) { return true; });
  EXPECT_TRUE(q.empty());
}

// A long mixed run against std::deque: the same entries in the same order throughout, as the
// front room is made (push_front) and reclaimed (push_back after many pop_front).
TEST(HeadQueue, BehavesAsADequeThroughALongMixedRun) {
  HeadQueue<int> q;
  std::deque<int> ref;
  unsigned state = 12345;
  const auto next = [&] { return state = state * 1103515245u + 12345u; };
  for (int i = 0; i < 20000; ++i) {
    const unsigned op = (next() >> 16) % 10;
    if (op < 4) {
      q.push_back(i);
      ref.push_back(i);
    } else if (op < 5) {
      q.push_front(-i);
      ref.push_front(-i);
    } else if (op < 9) {
      if (!ref.empty()) {
        ASSERT_EQ(q.front(), ref.front());
        q.pop_front();
        ref.pop_front();
      }
    } else if (!ref.empty()) {
      const auto at = static_cast<std::ptrdiff_t>((next() >> 16) % ref.size());
      q.insert(q.begin() + at, 100000 + i);
      ref.insert(ref.begin() + at, 100000 + i);
    }
    ASSERT_EQ(q.size(), ref.size());
    ASSERT_EQ(q.empty(), ref.empty());
    if (!ref.empty()) {
      ASSERT_EQ(q.front(), ref.front());
      ASSERT_EQ(q.back(), ref.back());
    }
  }
  EXPECT_EQ(Items(q), std::vector<int>(ref.begin(), ref.end()));
}

}  // namespace
}  // namespace robosched::engine
