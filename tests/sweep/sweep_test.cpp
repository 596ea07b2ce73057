// Sweep files, point derivation, seeded randomization, results files and summaries.
#include "robosched/sweep/sweep.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/common/csv_writer.hpp"
#include "robosched/common/random.hpp"
#include "robosched/sweep/results.hpp"
#include "robosched/sweep/runner.hpp"
#include "robosched/sweep/summary.hpp"
#include "support/test_support.hpp"

namespace robosched::sweep {
namespace {

namespace fs = std::filesystem;

const std::string kSrc = ROBOSCHED_SOURCE_DIR;

class SweepTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string Read(const std::string& name) {
    std::ifstream in(dir_ / name, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  robosched::testing::TempDir tmp_;  // Removed with the fixture.
  fs::path dir_ = tmp_.path();
};

const std::string kJobsBase = kSrc + "/experiments/sweeps/base/paper_jobs.yaml";
const std::string kGeoBase = kSrc + "/experiments/scenarios/paper_setting1.yaml";

TEST_F(SweepTest, PointsFollowFromTheIndexSeedsFastest) {
  const auto sw = Sweep::Load(Write("s.yaml", "base: " + kJobsBase + R"(
axes:
  scheduler: [sjf, rr]
  quantum_s: [10, 20]
  priorities: [[1, 1, 1, 2, 2, 2], [2, 2, 2, 1, 1, 1]]
  arrival: [start, {every_s: 20}, {poisson_per_s: 0.1}]
  switch_cost_factor: {from: 0, to: 1, step: 0.5}
  instances: [1, 2]
  seeds: {count: 4}
)"));
  // (sjf, rr10, rr20) x 2 x 3 x 3 x 2 x 4
  EXPECT_EQ(sw->size(), 3u * 2 * 3 * 3 * 2 * 4);
  const PointParams p0 = sw->Params(0);
  EXPECT_EQ(p0.scheduler, "sjf");
  EXPECT_EQ(p0.quantum_s, 0.0);
  EXPECT_EQ(p0.seed, 0u);
  EXPECT_EQ(sw->Params(1).seed, 1u);
  EXPECT_EQ(sw->Params(4).instances, 2);
  EXPECT_EQ(sw->Params(8).switch_cost_factor, 0.5);
  const PointParams last = sw->Params(sw->size() - 1);
  EXPECT_EQ(last.scheduler, "rr");
  EXPECT_EQ(last.quantum_s, 20.0);
  EXPECT_EQ(last.priorities, (std::vector<int>{2, 2, 2, 1, 1, 1}));
  EXPECT_EQ(last.arrival.Label(), "poisson:0.1");
  EXPECT_EQ(last.seed, 3u);
  // Instances: six more jobs; the copies' processes belong to the same behaviors.
  Episode ep;
  sw->Build(sw->Params(4), ep);
  EXPECT_EQ(ep.scenario.objects.size(), 12u);
  EXPECT_EQ(ep.scenario.objects[6].resource.id, "red_1.2");
  EXPECT_EQ(sw->Run(4).processes.size(), 12u);
}

TEST_F(SweepTest, PermutationsAreLexicographic) {
  const auto sw =
      Sweep::Load(Write("s.yaml", "base: " + kGeoBase + "\naxes: {priorities: permutations}\n"));
  ASSERT_EQ(sw->size(), 6u);
  std::set<std::vector<int>> seen;
  for (std::uint64_t i = 0; i < 6; ++i) seen.insert(sw->Params(i).priorities);
  EXPECT_EQ(seen.size(), 6u);
  EXPECT_EQ(sw->Params(0).priorities, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(sw->Params(5).priorities, (std::vector<int>{3, 2, 1}));  // the paper's
}

TEST_F(SweepTest, TheDefaultPointIsTheBaseScenario) {
  // No axes, no jitter: the one point is the base scenario, bit for bit.
  const auto sw = Sweep::Load(Write("s.yaml", "base: " + kGeoBase + "\n"));
  ASSERT_EQ(sw->size(), 1u);
  const Scenario base = LoadScenario(kGeoBase);
  const auto policy = MakePolicy(base.scheduler, base.quantum_s);
  const RunResult a = Simulate(base, *policy);
  const RunResult b = sw->Run(0);
  EXPECT_EQ(a.total, b.total);
  EXPECT_EQ(a.context_switches(), b.context_switches());
  EXPECT_EQ(a.task_motion, b.task_motion);
}

TEST_F(SweepTest, ArrivalsAndJitterAreSeededAndDocumented) {
  const auto sw = Sweep::Load(Write("s.yaml", "base: " + kGeoBase + R"(
base_seed: 7
task_objects: [cube_red_1, cylinder_green_1, box_blue_1, cube_red_2, cylinder_green_2, box_blue_2]
jitter: {position_m: 0.01, arrival_s: 2}
axes:
  arrival: [{every_s: 20}]
  seeds: [5, 6]
)"));
  Episode a, b, c;
  sw->Build(sw->Params(0), a);
  sw->Build(sw->Params(0), b);
  sw->Build(sw->Params(1), c);
  const Scenario base = LoadScenario(kGeoBase);
  // The point's numbers: splitmix64 from the documented seed derivation.
  EXPECT_EQ(PointRngSeed(7, 5), DeriveSeed(7, 5));
  SplitMixRandom rng(PointRngSeed(7, 5));
  for (std::size_t k = 0; k < 6; ++k) {
    const ScenarioObject& o = a.scenario.objects[3 + k];  // after the three bins
    const double arrival = 20.0 * static_cast<double>(k) + rng.Uniform(0.0, 2.0);
    EXPECT_EQ(o.arrival_s, arrival);
    const double dx = rng.Uniform(-0.01, 0.01), dy = rng.Uniform(-0.01, 0.01);
    EXPECT_EQ(o.resource.pose.position.x(), base.objects[3 + k].resource.pose.position.x() + dx);
    EXPECT_EQ(o.resource.pose.position.y(), base.objects[3 + k].resource.pose.position.y() + dy);
    EXPECT_EQ(o.arrival_s, b.scenario.objects[3 + k].arrival_s);
    EXPECT_NE(o.arrival_s, c.scenario.objects[3 + k].arrival_s);
  }
  EXPECT_EQ(a.scenario.objects[0].arrival_s, 0.0);  // the bins are not task objects
  EXPECT_EQ(a.scenario.objects[0].resource.pose.position, base.objects[0].resource.pose.position);
}

TEST_F(SweepTest, SwitchCostFactorScalesContextSwitchMoves) {
  const auto sw = Sweep::Load(Write("s.yaml", "base: " + kGeoBase + R"(
axes: {scheduler: [fcfs], switch_cost_factor: [0, 1, 2]}
)"));
  const RunResult r0 = sw->Run(0), r1 = sw->Run(1), r2 = sw->Run(2);
  EXPECT_EQ(r1.context_switches(), 5);
  EXPECT_LT(r0.switch_motion, r1.switch_motion);
  EXPECT_LT(r1.switch_motion, r2.switch_motion);
  EXPECT_LT(r1.total, r2.total);
  // Jobs model: each dispatch costs jobs_switch_cost_s x factor.
  const auto jobs = Sweep::Load(Write("j.yaml", "base: " + kJobsBase + R"(
jobs_switch_cost_s: 10
axes: {scheduler: [fcfs], switch_cost_factor: [0, 2]}
)"));
  const RunResult j0 = jobs->Run(0), j2 = jobs->Run(1);
  EXPECT_EQ(j0.switch_motion, SimTime::Zero());
  EXPECT_EQ(j2.switch_motion, SimTime::Seconds(6 * 20.0));  // six dispatches of 20 s
  EXPECT_EQ(j2.total, j0.total + SimTime::Seconds(6 * 20.0));
}

TEST_F(SweepTest, SpeedFactorSpeedsUpTheRobotAndTheJobs) {
  const auto geo =
      Sweep::Load(Write("s.yaml", "base: " + kGeoBase + "\naxes: {speed_factor: [1, 2]}\n"));
  EXPECT_LT(geo->Run(1).task_motion, geo->Run(0).task_motion);
  const auto jobs = Sweep::Load(Write(
      "j.yaml", "base: " + kJobsBase + "\naxes: {scheduler: [fcfs], speed_factor: [1, 2]}\n"));
  EXPECT_NEAR(jobs->Run(1).task_motion.seconds() * 2, jobs->Run(0).task_motion.seconds(), 1e-6);
}

void ExpectError(const std::string& path, const std::string& what) {
  try {
    Sweep::Load(path);
    ADD_FAILURE() << "no error for " << path << ", expected " << what;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
  }
}

TEST_F(SweepTest, BadInputIsRefusedWithFileLineAndField) {
  const std::string b = "base: " + kJobsBase + "\n";
  ExpectError(Write("a.yaml", b + "axes: {scheduler: [rr], quantum_s: [10], colour: [red]}\n"),
              "field 'axes.colour': unknown field");
  ExpectError(
      Write("b.yaml", b + "axes: {scheduler: [rr], quantum_s: {from: 50, to: 10, step: 5}}\n"),
      "field 'axes.quantum_s': empty range");
  ExpectError(Write("c.yaml", b + "axes: {scheduler: [rr], quantum_s: [10, 0]}\n"),
              "field 'axes.quantum_s[1]'");
  ExpectError(Write("d.yaml", b + "axes: {scheduler: [rr], quantum_s: [-5]}\n"),
              "field 'axes.quantum_s[0]'");
  ExpectError(Write("e.yaml", b + "axes: {scheduler: [rr], quantum_s: []}\n"),
              "expected at least one value");
  ExpectError(Write("f.yaml", b + "axes: {seeds: {count: 0}}\n"), "empty range");
  ExpectError(Write("g.yaml", b + "axes: {scheduler: [lottery]}\n"), "unknown scheduler 'lottery'");
  ExpectError(Write("h.yaml", b + "axes: {scheduler: [rr]}\n"), "rr needs axes.quantum_s");
  ExpectError(Write("i.yaml", b + "axes: {priorities: [[1, 2]]}\n"), "expected 6 priorities");
  ExpectError(Write("j.yaml", b + "axes: {arrival: [sometimes]}\n"), "unknown arrival pattern");
  ExpectError(Write("k.yaml", "base: nowhere.yaml\n"), "not found");
  ExpectError(Write("l.yaml", b + "task_objects: [ghost]\n"), "no object 'ghost'");
  ExpectError(Write("m.yaml", b + "axes: {quantum_s: [10]}\n"), "only rr does");
}

TEST(SweepSelection, CountsShardsAndRanges) {
  Selection s{0, 10, 0, 1};
  EXPECT_EQ(s.Count(), 10u);
  s = {3, 10, 1, 3};  // 4, 7
  EXPECT_EQ(s.Count(), 2u);
  EXPECT_TRUE(s.Contains(7));
  EXPECT_FALSE(s.Contains(1));
  s = {0, 10, 2, 4};  // 2, 6
  EXPECT_EQ(s.Count(), 2u);
  EXPECT_EQ(RemainingPoints(s, {1, 2, 3}), 1u);
}

TEST_F(SweepTest, CsvResumeDropsAPartialLastLine) {
  const std::string path = (dir_ / "r.csv").string();
  const SweepIdentity id{"x-1", "x", "", ""};
  std::vector<std::uint64_t> done;
  {
    auto sink = OpenResults(path, id, OpenMode::kNew, &done);
    sink->Add("0,a\n");
    sink->Add("1,b\n");
    sink->Commit();
  }
  std::ofstream(path, std::ios::app) << "2,trunc";  // the run died mid-line
  auto sink = OpenResults(path, id, OpenMode::kResume, &done);
  EXPECT_EQ(done, (std::vector<std::uint64_t>{0, 1}));
  sink->Add("2,c\n");
  sink.reset();
  EXPECT_EQ(Read("r.csv"), CsvHeader() + "0,a\n1,b\n2,c\n");
}

TEST_F(SweepTest, RunnerOrderIsIndependentOfThreads) {
  const auto sw = Sweep::Load(Write("s.yaml", "base: " + kJobsBase + R"(
jitter: {arrival_s: 3}
axes: {scheduler: [sjf, rr], quantum_s: [20, 40], seeds: {count: 10}}
)"));
  std::string out[3];
  for (int j : {1, 2, 3}) {
    const std::string path = (dir_ / fmt::format("r{}.csv", j)).string();
    std::vector<std::uint64_t> done;
    auto sink = OpenResults(path, IdentityOf(*sw), OpenMode::kNew, &done);
    RunOptions opt;
    opt.jobs = j;
    opt.selection = {0, sw->size(), 0, 1};
    opt.progress = false;
    opt.commit_rows = 7;
    MpiSession mpi;
    EXPECT_EQ(RunSweep(*sw, opt, sink.get(), mpi).points, 30u);
    sink.reset();
    out[j - 1] = Read(fmt::format("r{}.csv", j));
  }
  EXPECT_EQ(out[0], out[1]);
  EXPECT_EQ(out[0], out[2]);
  std::string expected = CsvHeader();
  for (std::uint64_t i = 0; i < 30; ++i) expected += sw->RunRow(i);
  EXPECT_EQ(out[0], expected);
}

TEST_F(SweepTest, SummaryGroupsAndIntervals) {
  EXPECT_DOUBLE_EQ(StudentT975(1), 12.706);
  EXPECT_NEAR(StudentT975(60), 2.000, 1e-3);
  EXPECT_NEAR(StudentT975(1000), 1.962, 1e-3);
  std::string csv = CsvHeader();
  const std::string tail = ",completed,6,{},5,0,0,10,1,1,1,1,0,1\n";
  int i = 0;
  for (const char* q : {"10", "10", "10", "20"}) {
    csv += fmt::format("{},rr,{},1 2 3,start,1,1,1,{}", i, q, i) +
           fmt::format(fmt::runtime(tail), 100 + 10 * i);
    ++i;
  }
  const std::string path = Write("r.csv", csv);
  SummaryOptions o;
  o.by = {"scheduler", "quantum"};
  o.metrics = {"total_s"};
  o.format = "csv";
  const std::string s = Summarize(path, o);
  // Group rr/10: 100, 110, 120: mean 110, sd 10, half width 4.303 * 10 / sqrt(3).
  EXPECT_NE(s.find("rr,10,3,0,110.000000,10.000000,85.156"), std::string::npos) << s;
  EXPECT_NE(s.find("rr,20,1,0,130.000000,0.000000,130.000000,130.000000"), std::string::npos) << s;
  o.by = {"colour"};
  EXPECT_THROW(Summarize(path, o), std::runtime_error);
}

// ---- model-option axes ----------------------------------------------------------------------

TEST(SweepRows, FixedDecimalsAreFmtsToTheLastDigit) {
  std::vector<double> xs = {0.0,       -0.0,         1.0 / 128, 3.0 / 128, 5.0 / 256, 0.0000005,
                            0.0000015, 2.5e-7,       1e-300,    5e-324,    0.1,       0.7,
                            152.6511,  1e6,          8.99e12,   9e12,      1e15,      -1e-9,
                            -3.25,     std::nan(""), HUGE_VAL};
  SplitMixRandom rng(7);
  for (int k = 0; k < 200000; ++k) {
    const double scale = std::ldexp(1.0, static_cast<int>(rng.Uniform(-40.0, 44.0)));
    xs.push_back(rng.Uniform(0.0, 1.0) * scale);
    // Exact ties at the 7th decimal: odd multiples of 2^-7 10^-6 ... dyadic ones only.
    xs.push_back(static_cast<double>(2 * (k % 5000) + 1) / 128.0);
  }
  for (double x : xs) {
    std::string got;
    AppendFixed6(got, x);
    ASSERT_EQ(got, fmt::format("{:.6f}", x)) << fmt::format("{:.17g}", x);
  }
}

TEST(SweepOptions, EveryTableEntrySetsAndReadsBackItsNames) {
  for (const OptionAxis& a : OptionAxes()) {
    ASSERT_FALSE(a.accepted.empty()) << a.name;
    for (std::string_view v : a.accepted) {
      Scenario sc;
      a.set(sc, v);
      EXPECT_EQ(std::string_view(a.get(sc)), v) << a.name;
    }
  }
  // A scenario's defaults are the first names (what unnamed axes leave alone).
  const Scenario def;
  EXPECT_STREQ(OptionAxes()[0].get(def), "instant");
  EXPECT_STREQ(OptionAxes()[1].get(def), "tail");
}

TEST_F(SweepTest, OptionAxesAreSweptAfterPrioritiesAndAddTheirColumns) {
  const auto sw = Sweep::Load(Write("s.yaml", "base: " + kJobsBase + R"(
axes:
  scheduler: [sjf, rr]
  quantum_s: [20]
  rr_new_process: [tail, head]
  preempt_at: [instant, segment_end, gripper_empty]
  seeds: {count: 2}
)"));
  EXPECT_EQ(sw->size(), 2u * 3 * 2 * 2);
  // Seeds fastest, then preempt_at, rr_new_process (table order), the scheduler slowest.
  const PointParams p = sw->Params(2 * 1 + 2 * 3 * 1 + 1);
  EXPECT_EQ(p.seed, 1u);
  ASSERT_EQ(p.options.size(), 2u);
  EXPECT_STREQ(p.options[0].axis->name, "preempt_at");
  EXPECT_EQ(p.options[0].value, "segment_end");
  EXPECT_STREQ(p.options[1].axis->name, "rr_new_process");
  EXPECT_EQ(p.options[1].value, "head");
  EXPECT_EQ(p.scheduler, "sjf");
  EXPECT_EQ(sw->Params(12).scheduler, "rr");
  Episode ep;
  sw->Build(p, ep);
  EXPECT_EQ(ep.scenario.preempt_at, PreemptAt::kSegmentEnd);
  EXPECT_EQ(ep.scenario.rr_new_process, RrNewProcess::kHead);
  sw->Build(sw->Params(0), ep);  // the storage is reused: the options are set again
  EXPECT_EQ(ep.scenario.preempt_at, PreemptAt::kInstant);
  EXPECT_EQ(ep.scenario.rr_new_process, RrNewProcess::kTail);
  // The columns: after seed, in table order, whatever the order in the file.
  const std::string header = sw->csv_header();
  EXPECT_NE(header.find(",seed,preempt_at,rr_new_process,outcome,"), std::string::npos) << header;
  const std::string row = sw->RunRow(2 * 1 + 2 * 3 * 1 + 1);
  EXPECT_NE(row.find(",1,segment_end,head,completed,"), std::string::npos) << row;
  EXPECT_EQ(SplitCsvRecord(row.substr(0, row.size() - 1)).size(), sw->columns().size());
  EXPECT_EQ(ColumnsOfHeader(SplitCsvRecord(header.substr(0, header.size() - 1))).size(),
            sw->columns().size());
}

TEST_F(SweepTest, UnnamedOptionAxesLeaveRowsAndIndicesAsTheyWere) {
  const std::string axes = R"(
jitter: {arrival_s: 2}
axes: {scheduler: [ps, rr], quantum_s: [20, 60], seeds: {count: 3}}
)";
  const auto old = Sweep::Load(Write("old.yaml", "base: " + kJobsBase + axes));
  EXPECT_EQ(old->csv_header(), CsvHeader());
  ASSERT_EQ(old->columns().size(), Columns().size());
  // The same sweep naming one value of preempt_at (the default): the same points, one more
  // column, the same metrics.
  const auto named =
      Sweep::Load(Write("named.yaml", "base: " + kJobsBase + axes.substr(0, axes.size() - 2) +
                                          ", preempt_at: [instant]}\n"));
  ASSERT_EQ(named->size(), old->size());
  for (std::uint64_t i = 0; i < old->size(); ++i) {
    EXPECT_TRUE(old->Params(i).options.empty());
    auto a = SplitCsvRecord(old->RunRow(i).substr(0, old->RunRow(i).size() - 1));
    auto b = SplitCsvRecord(named->RunRow(i).substr(0, named->RunRow(i).size() - 1));
    ASSERT_EQ(b.size(), a.size() + 1);
    EXPECT_EQ(b[9], "instant");
    b.erase(b.begin() + 9);
    EXPECT_EQ(a, b) << "point " << i;
  }
}

TEST_F(SweepTest, PreemptionPointsChangeTheGeometricEpisode) {
  const auto sw = Sweep::Load(Write("s.yaml", "base: " + kGeoBase + R"(
axes: {scheduler: rr, quantum_s: [20], preempt_at: [instant, gripper_empty]}
)"));
  ASSERT_EQ(sw->size(), 2u);
  const RunResult instant = sw->Run(0), empty = sw->Run(1);
  EXPECT_EQ(instant.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(empty.outcome, RunOutcome::kCompleted);
  // Preempting only with an empty gripper saves the deploy and regrasp moves of a switch.
  EXPECT_LT(empty.switch_motion, instant.switch_motion);
}

TEST_F(SweepTest, BadOptionValuesNameFileLineAndTheAcceptedNames) {
  const std::string b = "base: " + kJobsBase + "\n";
  const std::string path = Write("o.yaml", b + "axes:\n  preempt_at: [instant, sometimes]\n");
  try {
    Sweep::Load(path);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path + ":3"), std::string::npos) << m;
    EXPECT_NE(m.find("axes.preempt_at[1]"), std::string::npos) << m;
    EXPECT_NE(m.find("'sometimes'; expected one of instant, segment_end, gripper_empty"),
              std::string::npos)
        << m;
  }
  ExpectError(Write("p.yaml", b + "axes: {rr_new_process: [first]}\n"),
              "expected one of tail, head");
  ExpectError(Write("q.yaml", b + "axes: {rr_new_process: []}\n"), "expected at least one value");
  ExpectError(Write("r.yaml", b + "axes: {preempt_at: {at: instant}}\n"), "expected a list");
  ExpectError(Write("t.yaml", b + "axes: {preempt: [instant]}\n"),
              "unknown field; expected one of: scheduler, quantum_s, priorities, arrival, "
              "speed_factor, switch_cost_factor, instances, seeds, preempt_at, rr_new_process");
}

TEST_F(SweepTest, OptionColumnsThroughResumeMergeSqliteAndSummaries) {
  const auto sw = Sweep::Load(Write("s.yaml", "name: opt\nbase: " + kJobsBase + R"(
axes: {scheduler: [rr], quantum_s: [20, 40], preempt_at: [instant, segment_end], seeds: {count: 3}}
)"));
  const auto old = Sweep::Load(Write("old.yaml", "name: old\nbase: " + kJobsBase + R"(
axes: {scheduler: [sjf, rr], quantum_s: [20], seeds: {count: 2}}
)"));
  auto run = [&](const Sweep& s, const std::string& path, Selection sel,
                 OpenMode mode = OpenMode::kNew) {
    std::vector<std::uint64_t> done;
    auto sink = OpenResults(path, IdentityOf(s), mode, &done,
                            [&sel](std::uint64_t p) { return sel.Contains(p); });
    RunOptions opt;
    opt.selection = sel;
    opt.done = done;
    opt.progress = false;
    MpiSession mpi;
    RunSweep(s, opt, sink.get(), mpi);
  };
  const std::uint64_t n = sw->size();
  std::string whole = sw->csv_header();
  for (std::uint64_t i = 0; i < n; ++i) whole += sw->RunRow(i);
  // CSV: shards merged are the whole; a resumed file too; another sweep's header is refused.
  run(*sw, (dir_ / "a.csv").string(), {0, n, 0, 2});
  run(*sw, (dir_ / "b.csv").string(), {0, n, 1, 2});
  const std::string merged = (dir_ / "m.csv").string();
  EXPECT_EQ(MergeResults({(dir_ / "b.csv").string(), (dir_ / "a.csv").string()}, merged), n);
  EXPECT_EQ(Read("m.csv"), whole);
  run(*sw, (dir_ / "r.csv").string(), {0, 5, 0, 1});
  run(*sw, (dir_ / "r.csv").string(), {0, n, 0, 1}, OpenMode::kResume);
  EXPECT_EQ(Read("r.csv"), whole);
  std::vector<std::uint64_t> done;
  EXPECT_THROW(OpenResults((dir_ / "r.csv").string(), IdentityOf(*old), OpenMode::kResume, &done),
               std::runtime_error);
  run(*old, (dir_ / "o.csv").string(), {0, old->size(), 0, 1});
  EXPECT_THROW(MergeResults({(dir_ / "a.csv").string(), (dir_ / "o.csv").string()},
                            (dir_ / "x.csv").string()),
               std::runtime_error);
  // SQLite: an old sweep's database takes the option column; both sweeps read back whole.
  const std::string db = (dir_ / "r.sqlite").string();
  run(*old, db, {0, old->size(), 0, 1});
  run(*sw, db, {0, n, 0, 1});
  // The same header (after `sweep`) and the same values (SQLite keeps numbers, not their text).
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows, csv_rows;
  ReadResults(
      db, sw->id(), [&](const std::vector<std::string>& h) { header = h; },
      [&](const std::vector<std::string>& f) { rows.emplace_back(f.begin() + 1, f.end()); });
  ReadResults(
      merged, "", [](const auto&) {},
      [&](const std::vector<std::string>& f) { csv_rows.push_back(f); });
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header[0], "sweep");
  EXPECT_EQ(CsvHeader(ColumnsOfHeader({header.begin() + 1, header.end()})), sw->csv_header());
  ASSERT_EQ(rows.size(), csv_rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), csv_rows[r].size());
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      char* end = nullptr;
      const double x = std::strtod(csv_rows[r][c].c_str(), &end);
      if (c != 3 && !csv_rows[r][c].empty() && *end == '\0') {
        EXPECT_DOUBLE_EQ(std::stod(rows[r][c]), x) << "row " << r << " column " << c;
      } else {
        EXPECT_EQ(rows[r][c], csv_rows[r][c]) << "row " << r << " column " << c;
      }
    }
  }
  std::size_t old_rows = 0;
  ReadResults(
      db, old->id(), [](const auto&) {},
      [&](const std::vector<std::string>& f) { old_rows += f[10].empty() ? 1 : 0; });
  EXPECT_EQ(old_rows, old->size());  // no preempt_at in the old sweep's rows
  // SQLite merge of a database without and one with the option column.
  const std::string db_old = (dir_ / "old.sqlite").string(),
                    db_opt = (dir_ / "opt.sqlite").string();
  run(*old, db_old, {0, old->size(), 0, 1});
  run(*sw, db_opt, {0, n, 0, 1});
  EXPECT_EQ(MergeResults({db_old, db_opt}, (dir_ / "both.sqlite").string()), n + old->size());
  SummaryOptions o;
  o.by = {"preempt_at", "quantum"};
  o.metrics = {"total_s"};
  o.format = "csv";
  o.sweep = sw->id();
  const std::string s = Summarize((dir_ / "both.sqlite").string(), o);
  EXPECT_NE(s.find("\nsegment_end,40,3,0,"), std::string::npos) << s;
  EXPECT_EQ(s, Summarize(merged, {o.by, o.metrics, "", "csv"}));
}

}  // namespace
}  // namespace robosched::sweep
