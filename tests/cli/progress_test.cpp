// The progress reporter of every command (robosched::sweep::Progress), on an injected clock:
// rate limiting, the terminal line against plain lines, notes between updates, the summary.
#include "robosched/sweep/progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace robosched::sweep {
namespace {

/// A clock the test moves and the text the reporter wrote.
struct Rig {
  double now = 100.0;
  std::vector<std::string> writes;
  ProgressSettings Settings(bool tty) {
    ProgressSettings s;
    s.label = "validate demo";
    s.unit = "motions";
    s.tty = tty;
    s.clock = [this] { return now; };
    s.write = [this](const std::string& text) { writes.push_back(text); };
    return s;
  }
  std::string All() const {
    std::string out;
    for (const auto& w : writes) out += w;
    return out;
  }
};

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Progress, PlainLinesAreRateLimitedByTheInterval) {
  Rig rig;
  Progress p(rig.Settings(false), 1000);
  // 100 updates over 25 s of the clock, 10 s apart at the least: two lines (at 10 and 20 s).
  for (int i = 1; i <= 100; ++i) {
    rig.now += 0.25;
    p.Update(static_cast<std::uint64_t>(i) * 10);
  }
  ASSERT_EQ(rig.writes.size(), 2u) << rig.All();
  EXPECT_EQ(rig.writes[0],
            "robosched: validate demo: 400/1000 motions (40.0%), 40 motions/s, ETA 0:15\n");
  EXPECT_EQ(rig.writes[1].rfind("robosched: validate demo: 800/1000 motions (80.0%)", 0), 0u)
      << rig.writes[1];
  EXPECT_EQ(rig.All().find('\r'), std::string::npos);
  // A shorter period gives more lines for the same work, never more than one per period.
  Rig fast;
  ProgressSettings s = fast.Settings(false);
  s.plain_interval_s = 1.0;
  Progress q(s, 1000);
  for (int i = 1; i <= 100; ++i) {
    fast.now += 0.25;
    q.Update(static_cast<std::uint64_t>(i) * 10);
  }
  EXPECT_EQ(fast.writes.size(), 25u);
}

TEST(Progress, TerminalLineIsRedrawnInPlaceAndClearedAtTheEnd) {
  Rig rig;
  ProgressSettings s = rig.Settings(true);
  s.summary = false;
  s.tty_interval_s = 0.25;
  Progress p(s, 50);
  for (int i = 1; i <= 50; ++i) {
    rig.now += 0.0625;  // redrawn at most every 0.25 s: every fourth update
    p.Update(static_cast<std::uint64_t>(i));
  }
  const std::string drawn = rig.All();
  EXPECT_EQ(Count(drawn, "\r"), 12u) << drawn;
  EXPECT_EQ(drawn.find('\n'), std::string::npos) << "one line, updated in place";
  EXPECT_NE(drawn.find("] 48/50 motions"), std::string::npos) << drawn;
  EXPECT_NE(drawn.find("[############################  ]"), std::string::npos) << drawn;
  p.Finish(50);
  // Without a summary the line is erased and nothing is left behind.
  EXPECT_EQ(rig.writes.back(), "\r\033[K");
}

TEST(Progress, NotesClearTheTerminalLineFirst) {
  Rig rig;
  Progress p(rig.Settings(true), 10);
  rig.now += 1.0;
  p.Update(3);
  p.Note("robosched: motion 3/10: ok");
  ASSERT_GE(rig.writes.size(), 3u);
  EXPECT_EQ(rig.writes[rig.writes.size() - 2], "\r\033[K");
  EXPECT_EQ(rig.writes.back(), "robosched: motion 3/10: ok\n");
  // The bar comes back at the next update, even within the interval.
  rig.now += 0.01;
  p.Update(4);
  EXPECT_EQ(rig.writes.back().rfind("\r 40.0% [", 0), 0u) << rig.writes.back();
}

TEST(Progress, SummaryAndTheEndOfPlainLines) {
  // With a summary: the count and the time.
  Rig rig;
  Progress p(rig.Settings(false), 8);
  rig.now += 4.0;
  p.Finish(8);
  ASSERT_EQ(rig.writes.size(), 1u);
  EXPECT_EQ(rig.writes[0], "robosched: validate demo: 8 motions in 4.00 s (2 motions/s)\n");
  // Without one: silence for short work, a closing line after plain lines.
  Rig quick;
  ProgressSettings s = quick.Settings(false);
  s.summary = false;
  Progress short_work(s, 8);
  quick.now += 4.0;
  short_work.Update(8);
  short_work.Finish(8);
  EXPECT_TRUE(quick.writes.empty()) << quick.All();
  Rig slow;
  s = slow.Settings(false);
  s.summary = false;
  Progress long_work(s, 8);
  slow.now += 11.0;
  long_work.Update(4);
  long_work.Finish(8);
  ASSERT_EQ(slow.writes.size(), 2u) << slow.All();
  EXPECT_EQ(slow.writes[1].rfind("robosched: validate demo: 8 motions in ", 0), 0u);
}

TEST(Progress, DisabledWritesNothingButNotes) {
  Rig rig;
  ProgressSettings s = rig.Settings(true);
  s.enabled = false;
  Progress p(s, 10);
  for (int i = 0; i < 10; ++i) {
    rig.now += 5.0;
    p.Update(static_cast<std::uint64_t>(i));
  }
  p.Finish(10);
  EXPECT_TRUE(rig.writes.empty()) << rig.All();
  p.Note("a line");
  EXPECT_EQ(rig.All(), "a line\n");
}

TEST(Progress, StderrSettingsTakeThePeriodFromTheEnvironment) {
  ::setenv("ROBOSCHED_PROGRESS_INTERVAL", "0.5", 1);
  EXPECT_DOUBLE_EQ(StderrProgress("x").plain_interval_s, 0.5);
  for (const char* bad : {"0", "-1", "abc", "1s", "nan"}) {
    ::setenv("ROBOSCHED_PROGRESS_INTERVAL", bad, 1);
    EXPECT_DOUBLE_EQ(StderrProgress("x").plain_interval_s, 10.0) << bad;
  }
  ::unsetenv("ROBOSCHED_PROGRESS_INTERVAL");
  const ProgressSettings s = StderrProgress("sweep demo", "points");
  EXPECT_DOUBLE_EQ(s.plain_interval_s, 10.0);
  EXPECT_EQ(s.label, "sweep demo");
  EXPECT_EQ(s.unit, "points");
}

}  // namespace
}  // namespace robosched::sweep
