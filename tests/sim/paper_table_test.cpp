// The shape of the paper's table (Sec. 4; PAPER-NOTES "Experiment"): the shipped Settings 1
// and 2 under PS, SJF and RR(q) for q = 20, 40, 60, 80, 160 s.

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "../support/test_support.hpp"

namespace robosched {
namespace {

const double kQuanta[] = {20, 40, 60, 80, 160};

struct Table {
  RunResult ps, sjf;
  std::vector<RunResult> rr;  // in kQuanta order
};

RunResult RunPolicy(const Scenario& sc, const std::string& name, double q = 0.0) {
  const auto policy = MakePolicy(name, q);
  SimOptions opt;
  opt.check_invariants = true;
  RunResult r = Simulate(sc, *policy, opt);
  EXPECT_EQ(r.outcome, RunOutcome::kCompleted) << r.scheduler;
  EXPECT_EQ(r.processes.size(), 6u) << r.scheduler;
  return r;
}

const Table& TableFor(int setting) {
  static std::map<int, Table> cache;
  auto it = cache.find(setting);
  if (it != cache.end()) return it->second;
  const auto path = testing::SourceDir() / "experiments/scenarios" /
                    ("paper_setting" + std::to_string(setting) + ".yaml");
  const Scenario sc = LoadScenario(path.string());
  Table t;
  t.ps = RunPolicy(sc, "ps");
  t.sjf = RunPolicy(sc, "sjf");
  for (double q : kQuanta) t.rr.push_back(RunPolicy(sc, "rr", q));
  return cache.emplace(setting, std::move(t)).first->second;
}

class PaperTableShape : public ::testing::TestWithParam<int> {};

TEST_P(PaperTableShape, RrFlowAndSwitchesDoNotRiseWithTheQuantum) {
  const Table& t = TableFor(GetParam());
  for (std::size_t i = 1; i < t.rr.size(); ++i) {
    SCOPED_TRACE(t.rr[i].scheduler);
    EXPECT_LE(t.rr[i].mean_flow_s(), t.rr[i - 1].mean_flow_s());
    EXPECT_LE(t.rr[i].total, t.rr[i - 1].total);  // the per-process column is total / 6
    EXPECT_LE(t.rr[i].context_switches(), t.rr[i - 1].context_switches());
  }
}

TEST_P(PaperTableShape, RrWaitDoesNotFallWithTheQuantum) {
  const Table& t = TableFor(GetParam());
  for (std::size_t i = 1; i < t.rr.size(); ++i) {
    SCOPED_TRACE(t.rr[i].scheduler);
    EXPECT_GE(t.rr[i].mean_wait_s(), t.rr[i - 1].mean_wait_s());
  }
}

TEST_P(PaperTableShape, Rr20HasTheLongestTotalAndTheMostSwitches) {
  const Table& t = TableFor(GetParam());
  const RunResult& rr20 = t.rr.front();
  std::vector<const RunResult*> others = {&t.ps, &t.sjf};
  for (std::size_t i = 1; i < t.rr.size(); ++i) others.push_back(&t.rr[i]);
  for (const RunResult* o : others) {
    SCOPED_TRACE(o->scheduler);
    EXPECT_GT(rr20.total, o->total);
    EXPECT_GT(rr20.context_switches(), o->context_switches());
  }
}

TEST_P(PaperTableShape, SjfMeanFlowIsAtMostPs) {
  const Table& t = TableFor(GetParam());
  EXPECT_LE(t.sjf.mean_flow_s(), t.ps.mean_flow_s());
}

TEST_P(PaperTableShape, SjfNeverPreempts) {
  const Table& t = TableFor(GetParam());
  for (const auto& p : t.sjf.processes) EXPECT_EQ(p.preemptions, 0) << p.process;
}

INSTANTIATE_TEST_SUITE_P(Settings, PaperTableShape, ::testing::Values(1, 2),
                         [](const auto& info) { return "Setting" + std::to_string(info.param); });

TEST(PaperTableSetting1, PsAndSjfRunOneProcessAfterAnother) {
  const Table& t = TableFor(1);
  EXPECT_EQ(t.ps.context_switches(), 5);
  EXPECT_EQ(t.sjf.context_switches(), 5);
}

// With q = 160 s each process fits into one slice (paper, Sec. 4), so RR(160) runs the six
// processes one after another: the minimum of 5 switches, no preemption, and each process's own
// work (first dispatch to termination, minus the context-switch work that brought it in, which
// the slice does not include) is at most one quantum. The last process would get fresh slices
// without a switch, so the job length is checked, not only the switch count.
TEST(PaperTable, Rr160FitsOneSlice) {
  const SimTime quantum = SimTime::Seconds(160);
  for (int setting : {1, 2}) {
    SCOPED_TRACE("setting " + std::to_string(setting));
    const RunResult& rr160 = TableFor(setting).rr.back();
    EXPECT_EQ(rr160.context_switches(), 5);
    std::map<std::string, SimTime> switch_in;
    for (const auto& sw : rr160.switches) switch_in[sw.to] += sw.deploy + sw.regrasp + sw.restore;
    for (const auto& p : rr160.processes) {
      SCOPED_TRACE(p.process);
      EXPECT_EQ(p.preemptions, 0);
      EXPECT_LE(p.terminated - p.first_active - switch_in[p.process], quantum);
    }
  }
}

}  // namespace
}  // namespace robosched
