// robosched sweep / merge / summarize and run --from-sweep, driven as a user would: the same
// bytes whatever the threads, ranks and shards; nothing lost after kill -9; clear errors.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "robosched/common/csv_writer.hpp"
#include "robosched/sweep/results.hpp"
#include "support/test_support.hpp"

namespace robosched::sweep {
namespace {

namespace fs = std::filesystem;

const std::string kSrc = ROBOSCHED_SOURCE_DIR;
const std::string kCli = ROBOSCHED_SWEEP_CLI;

struct CliRun {
  int code;
  std::string out;
};

CliRun Cli(const std::string& args, const std::string& prefix = "") {
  const fs::path log = fs::temp_directory_path() /
                       fmt::format("robosched_sweep_cli_{}.log", static_cast<long>(::getpid()));
  const std::string cmd = prefix + " " + kCli + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool HaveMpirun() { return std::system("command -v mpirun > /dev/null 2>&1") == 0; }

/// mpirun as root in a sandbox without ssh: only local ranks, shared-memory transport (and no
/// leak reports from MPI in sanitizer builds).
const char* kMpirun =
    "ASAN_OPTIONS=detect_leaks=0 OMPI_MCA_plm=isolated "
    "OMPI_MCA_btl_vader_single_copy_mechanism=none "
    "OMPI_MCA_rmaps_base_oversubscribe=1 mpirun --allow-run-as-root --oversubscribe "
    "--mca btl self,vader -n 2";

class SweepCli : public ::testing::Test {
 protected:
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(P(name)) << text;
    return P(name);
  }
  static std::string Read(const std::string& path) { return ReadAll(path); }
  /// Every row of a results file (CSV or SQLite) joined, for content comparisons.
  static std::string Rows(const std::string& path) {
    std::string out;
    ReadResults(
        path, "",
        [&](const std::vector<std::string>& h) { out += fmt::format("{}\n", fmt::join(h, ",")); },
        [&](const std::vector<std::string>& f) { out += fmt::format("{}\n", fmt::join(f, ",")); });
    return out;
  }
  /// A small jobs-model sweep: 4 scheduler configurations x 2 arrivals x 2 costs x 5 seeds.
  std::string SmallSweep() {
    return Write("small.yaml",
                 "name: small\nbase: " + kSrc + "/experiments/sweeps/base/paper_jobs.yaml\n" + R"(
base_seed: 99
jobs_switch_cost_s: 20
jitter: {arrival_s: 5}
axes:
  scheduler: [ps, rr]
  quantum_s: {from: 20, to: 60, step: 20}
  arrival: [start, {poisson_per_s: 0.05}]
  switch_cost_factor: [0.5, 1]
  seeds: {count: 5}
)");
  }
  robosched::testing::TempDir tmp_;  // Removed with the fixture.
  fs::path dir_ = tmp_.path();
};

TEST_F(SweepCli, ThreadsAndRanksGiveTheSameBytes) {
  const std::string sweep = SmallSweep();
  const CliRun one = Cli("sweep " + sweep + " -o " + P("j1.csv") + " --jobs 1");
  ASSERT_EQ(one.code, 0) << one.out;
  EXPECT_NE(one.out.find("80 points"), std::string::npos) << one.out;
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("j2.csv") + " --jobs 2 -q").code, 0);
  const std::string ref = Read(P("j1.csv"));
  EXPECT_EQ(std::count(ref.begin(), ref.end(), '\n'), 81);
  EXPECT_EQ(ref, Read(P("j2.csv")));
  if (!HaveMpirun()) GTEST_SKIP() << "mpirun not found";
  const CliRun mpi = Cli("sweep " + sweep + " -o " + P("m2.csv") + " --jobs 1 -q", kMpirun);
  ASSERT_EQ(mpi.code, 0) << mpi.out;
  EXPECT_EQ(ref, Read(P("m2.csv")));
  const CliRun mpi2 =
      Cli("sweep " + sweep + " -o " + P("m22.csv") + " --jobs 2 --points 3:77 -q", kMpirun);
  ASSERT_EQ(mpi2.code, 0) << mpi2.out;
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("p.csv") + " --points 3:77 -q").code, 0);
  EXPECT_EQ(Read(P("p.csv")), Read(P("m22.csv")));
}

TEST_F(SweepCli, ShardsMergedEqualTheWhole) {
  const std::string sweep = SmallSweep();
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("all.csv") + " -q").code, 0);
  std::string shards, dbs;
  for (int i = 0; i < 3; ++i) {
    const CliRun r =
        Cli(fmt::format("sweep {} -o {} --shard {}/3 -q", sweep, P(fmt::format("s{}.csv", i)), i));
    ASSERT_EQ(r.code, 0) << r.out;
    shards += fmt::format(" {}", P(fmt::format("s{}.csv", i)));
    ASSERT_EQ(Cli(fmt::format("sweep {} -o {} --shard {}/3 -q", sweep,
                              P(fmt::format("s{}.sqlite", i)), i))
                  .code,
              0);
    dbs += fmt::format(" {}", P(fmt::format("s{}.sqlite", i)));
  }
  const CliRun m = Cli("merge" + shards + " -o " + P("merged.csv"));
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_EQ(Read(P("all.csv")), Read(P("merged.csv")));
  // Ranges too; and the SQLite shards hold the same rows as one SQLite run.
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("a.csv") + " --points :33 -q").code, 0);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("b.csv") + " --points 33: -q").code, 0);
  ASSERT_EQ(Cli("merge " + P("b.csv") + " " + P("a.csv") + " -o " + P("ab.csv")).code, 0);
  EXPECT_EQ(Read(P("all.csv")), Read(P("ab.csv")));
  ASSERT_EQ(Cli("merge" + dbs + " -o " + P("merged.sqlite")).code, 0);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("all.sqlite") + " -q").code, 0);
  EXPECT_EQ(Rows(P("all.sqlite")), Rows(P("merged.sqlite")));
  // A shard merged twice is refused.
  const CliRun dup = Cli("merge " + P("s0.csv") + " " + P("s0.csv") + " -o " + P("dup.csv"));
  EXPECT_EQ(dup.code, 2);
  EXPECT_NE(dup.out.find("more than one input"), std::string::npos) << dup.out;
}

/// Starts a sweep as a child process, kills it with SIGKILL once `min_rows` rows are
/// committed to `out` (CSV) or the database file has grown, and returns the rows committed.
void KillMidRun(const std::string& sweep, const std::string& out, int min_rows) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execl(kCli.c_str(), kCli.c_str(), "sweep", sweep.c_str(), "-o", out.c_str(), "--jobs", "1",
            "--commit-every", "16", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    int rows = 0;
    if (out.ends_with(".csv")) {
      const std::string text = ReadAll(out);
      rows = static_cast<int>(std::count(text.begin(), text.end(), '\n')) - 1;
    } else if (fs::exists(out + "-wal") || fs::exists(out)) {
      try {
        ReadResults(
            out, "", [](const auto&) {}, [&](const auto&) { ++rows; });
      } catch (const std::exception&) {
      }
    }
    if (rows >= min_rows) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep ended before it was killed";
}

TEST_F(SweepCli, KilledAndResumedEqualsUninterrupted) {
  // 12 scheduler configurations x 500 seeds: long enough to be killed mid-run.
  const std::string sweep =
      Write("big.yaml", "name: big\nbase: " + kSrc + "/experiments/sweeps/base/paper_jobs.yaml\n" +
                            R"(
jobs_switch_cost_s: 20
jitter: {arrival_s: 5}
axes:
  scheduler: [ps, sjf, rr]
  quantum_s: {from: 10, to: 100, step: 10}
  seeds: {count: 500}
)");
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("whole.csv") + " -q").code, 0);
  const std::string whole = Read(P("whole.csv"));
  KillMidRun(sweep, P("cut.csv"), 100);
  std::string cut = Read(P("cut.csv"));
  const auto rows = std::count(cut.begin(), cut.end(), '\n') - 1;
  EXPECT_GE(rows, 100);
  EXPECT_LT(rows, 6000) << "not killed mid-run";
  std::ofstream(P("cut.csv"), std::ios::app) << "4711,rr,3";  // as if killed mid-write
  const CliRun resumed = Cli("sweep " + sweep + " -o " + P("cut.csv") + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("already in"), std::string::npos) << resumed.out;
  EXPECT_EQ(whole, Read(P("cut.csv")));
  // Resuming a complete sweep runs nothing and changes nothing.
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("cut.csv") + " --resume -q").code, 0);
  EXPECT_EQ(whole, Read(P("cut.csv")));

  // SQLite: committed transactions survive; the resumed database holds every point once.
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("whole.sqlite") + " -q").code, 0);
  KillMidRun(sweep, P("cut.sqlite"), 100);
  const CliRun again = Cli("sweep " + sweep + " -o " + P("cut.sqlite") + " -q");
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.out.find("--resume"), std::string::npos) << again.out;
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("cut.sqlite") + " --resume -q").code, 0);
  EXPECT_EQ(Rows(P("whole.sqlite")), Rows(P("cut.sqlite")));
}

TEST_F(SweepCli, APointRerunAloneEqualsItsRow) {
  // The geometric paper episode with jitter, speed and switch-cost axes.
  const std::string sweep = Write("geo.yaml", "name: geo\nbase: " + kSrc +
                                                  "/experiments/scenarios/paper_setting1.yaml\n" +
                                                  R"(
task_objects: [cube_red_1, cylinder_green_1, box_blue_1, cube_red_2, cylinder_green_2, box_blue_2]
jitter: {position_m: 0.02, arrival_s: 10}
axes:
  scheduler: [sjf, rr]
  quantum_s: [60]
  arrival: [{every_s: 20}]
  speed_factor: [1, 1.5]
  switch_cost_factor: [1, 2]
  instances: [1, 2]
  seeds: [3]
)");
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("geo.csv") + " -q").code, 0);
  std::istringstream rows(Read(P("geo.csv")));
  std::string header, line;
  std::getline(rows, header);
  for (int n = 0; std::getline(rows, line); ++n) {
    const CliRun r = Cli(fmt::format("run --from-sweep {} --point {} --format row", sweep, n));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(r.out, header + "\n" + line + "\n") << "point " << n;
  }
  const CliRun text = Cli("run --from-sweep " + sweep + " --point 15");
  EXPECT_EQ(text.code, 0) << text.out;
  EXPECT_NE(text.out.find("pick_red#4"), std::string::npos) << text.out;  // instances: 2
  const CliRun beyond = Cli("run --from-sweep " + sweep + " --point 16");
  EXPECT_EQ(beyond.code, 2);
  EXPECT_NE(beyond.out.find("beyond the sweep's 16 points"), std::string::npos) << beyond.out;
}

TEST_F(SweepCli, BadInputFailsBeforeAnyWork) {
  const std::string base = "base: " + kSrc + "/experiments/sweeps/base/paper_jobs.yaml\n";
  struct Case {
    std::string sweep, args, message;
  };
  const Case cases[] = {
      {base + "axes: {scheduler: [rr], quantum_s: [10], colours: [red]}\n", "",
       "field 'axes.colours': unknown field"},
      {base + "axes: {scheduler: [rr], quantum_s: {from: 30, to: 10, step: 10}}\n", "",
       "empty range"},
      {base + "axes: {scheduler: [rr], quantum_s: [0]}\n", "", "expected a number > 0"},
      {base + "axes: {scheduler: [rr], quantum_s: [-10]}\n", "", "expected a number > 0"},
      {base + "axes: {seeds: {count: 40}}\n", "--max-points 10", "pass --yes"},
      {base + "axes: {seeds: {count: 40}}\n", "--points 30:10", "empty range"},
      {base + "axes: {seeds: {count: 40}}\n", "--points 0:41", "beyond the sweep's 40 points"},
      {base + "axes: {seeds: {count: 40}}\n", "--shard 3/3", "expected 0 <= i < N"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string sweep = Write(fmt::format("bad{}.yaml", i), c.sweep);
    const std::string out = P(fmt::format("bad{}.csv", i++));
    const CliRun r = Cli("sweep " + sweep + " -o " + out + " " + c.args);
    EXPECT_EQ(r.code, 2) << c.sweep;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "work started for " << c.sweep;
  }
  const CliRun txt = Cli("sweep " + Write("ok.yaml", base) + " -o " + P("r.txt"));
  EXPECT_EQ(txt.code, 2);
  EXPECT_NE(txt.out.find("must end in .csv"), std::string::npos) << txt.out;
  const std::string many = Write("many.yaml", base + "axes: {seeds: {count: 40}}\n");
  EXPECT_EQ(Cli("sweep " + many + " -o " + P("y.csv") + " --max-points 10 --yes -q").code, 0);
}

TEST_F(SweepCli, SqliteAppendsSweepsAndSummarizes) {
  const std::string sweep = SmallSweep();
  const std::string other = Write("other.yaml", "name: other\nbase: " + kSrc +
                                                    "/experiments/sweeps/base/paper_jobs.yaml\n" +
                                                    "axes: {scheduler: [fcfs, sjf]}\n");
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("r.sqlite") + " -q").code, 0);
  ASSERT_EQ(Cli("sweep " + other + " -o " + P("r.sqlite") + " -q").code, 0);
  const CliRun all = Cli("summarize " + P("r.sqlite") + " --by scheduler,quantum");
  ASSERT_EQ(all.code, 0) << all.out;
  EXPECT_NE(all.out.find("82 rows in 6 groups"), std::string::npos) << all.out;
  const CliRun csv = Cli("summarize " + P("r.sqlite") + " --by scheduler --metrics total_s " +
                         "--format csv --sweep " + "nonesuch");
  EXPECT_EQ(csv.out,
            "scheduler,n,failed,total_s_mean,total_s_sd,total_s_ci95_lo,total_s_ci95_hi\n");
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("r.csv") + " -q").code, 0);
  const CliRun c = Cli("summarize " + P("r.csv") + " --by scheduler,quantum --format csv");
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("rr,40,20,0,"), std::string::npos) << c.out;
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "no matplotlib";
  const std::string script = kSrc + "/experiments/plot_sweep.py";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " curves " + P("r.csv") + " " + P("c.png") +
                         " --metric mean_flow_s > /dev/null 2>&1")
                            .c_str()),
            0);
  EXPECT_EQ(
      std::system(("/usr/bin/python3 " + script + " heatmap " + P("r.sqlite") + " " + P("h.png") +
                   " --x quantum_s --y switch_cost_factor --metric total_s > /dev/null 2>&1")
                      .c_str()),
      0);
  EXPECT_GT(fs::file_size(P("c.png")), 1000u);
  EXPECT_GT(fs::file_size(P("h.png")), 1000u);
}

TEST_F(SweepCli, ExistingResultsAreRefusedWithoutResumeOrForce) {
  const std::string sweep = SmallSweep();
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("r.csv") + " -q").code, 0);
  const std::string whole = Read(P("r.csv"));
  // Someone else's file in the way: refused, left alone.
  const std::string mine = "point,precious\n1,2\n";
  std::ofstream(P("mine.csv")) << mine;
  const CliRun refused = Cli("sweep " + sweep + " -o " + P("mine.csv") + " -q");
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_NE(refused.out.find("use --resume to continue or --force to overwrite"), std::string::npos)
      << refused.out;
  EXPECT_EQ(Read(P("mine.csv")), mine);
  // A partial run of the same sweep: refused too (not silently replaced).
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("part.csv") + " --points :10 -q").code, 0);
  const std::string part = Read(P("part.csv"));
  EXPECT_EQ(Cli("sweep " + sweep + " -o " + P("part.csv") + " -q").code, 2);
  EXPECT_EQ(Read(P("part.csv")), part);
  // --force overwrites, --resume continues; both give the whole sweep.
  const CliRun forced = Cli("sweep " + sweep + " -o " + P("mine.csv") + " --force -q");
  ASSERT_EQ(forced.code, 0) << forced.out;
  EXPECT_EQ(Read(P("mine.csv")), whole);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("part.csv") + " --resume -q").code, 0);
  EXPECT_EQ(Read(P("part.csv")), whole);
  EXPECT_EQ(Cli("sweep " + sweep + " -o " + P("part.csv") + " --resume --force -q").code, 2);

  // SQLite: another sweep's rows stay; this sweep's selected points are refused, or replaced
  // with --force.
  const std::string other = Write("other.yaml", "name: other\nbase: " + kSrc +
                                                    "/experiments/sweeps/base/paper_jobs.yaml\n" +
                                                    "axes: {scheduler: [fcfs, sjf]}\n");
  ASSERT_EQ(Cli("sweep " + other + " -o " + P("r.sqlite") + " -q").code, 0);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("r.sqlite") + " --points :40 -q").code, 0);
  const std::string before = Rows(P("r.sqlite"));
  const CliRun again = Cli("sweep " + sweep + " -o " + P("r.sqlite") + " -q");
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.out.find("40 of the selected points"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("--force to overwrite"), std::string::npos) << again.out;
  EXPECT_EQ(Rows(P("r.sqlite")), before);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("r.sqlite") + " --force -q").code, 0);
  ASSERT_EQ(Cli("sweep " + other + " -o " + P("all.sqlite") + " -q").code, 0);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("all.sqlite") + " -q").code, 0);
  EXPECT_EQ(Rows(P("r.sqlite")), Rows(P("all.sqlite")));

  // merge writes a new file; an existing output needs --force.
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("b.csv") + " --points 10: -q").code, 0);
  std::ofstream(P("merged.csv")) << mine;
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("a.csv") + " --points :10 -q").code, 0);
  const CliRun exists = Cli("merge " + P("a.csv") + " " + P("b.csv") + " -o " + P("merged.csv"));
  EXPECT_EQ(exists.code, 2);
  EXPECT_NE(exists.out.find("--force to overwrite"), std::string::npos) << exists.out;
  EXPECT_EQ(Read(P("merged.csv")), mine);
  ASSERT_EQ(
      Cli("merge " + P("a.csv") + " " + P("b.csv") + " -o " + P("merged.csv") + " --force").code,
      0);
  EXPECT_EQ(Read(P("merged.csv")), whole);
}

TEST_F(SweepCli, MergeAndSummarizeCheckEveryRow) {
  const std::string sweep = SmallSweep();
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("a.csv") + " --points :10 -q").code, 0);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("b.csv") + " --points 10: -q").code, 0);
  const std::string good = Read(P("b.csv"));
  // The third line of b.csv (point 11) spoilt in each way; the file and line are named.
  std::istringstream lines(good);
  std::vector<std::string> rows;
  for (std::string l; std::getline(lines, l);) rows.push_back(l);
  ASSERT_GT(rows.size(), 3u);
  const std::vector<std::string> f = SplitCsvRecord(rows[2]);
  const std::size_t total = 11;  // total_s
  ASSERT_EQ(f.size(), 22u);
  ASSERT_EQ(f[9], "completed");
  auto with = [&](std::size_t col, const std::string& value) {
    std::vector<std::string> g = f;
    g[col] = value;
    return fmt::format("{}", fmt::join(g, ","));
  };
  struct Case {
    std::string name, row, merge_message, summary_message;
  };
  const Case cases[] = {
      {"short", rows[2].substr(0, rows[2].rfind(',')), "21 fields", "21 fields"},
      {"extra", rows[2] + ",7", "23 fields", "23 fields"},
      {"text", with(total, "fast"), "field 'total_s': expected a number, got 'fast'",
       "field 'total_s': expected a finite number in a completed run, got 'fast'"},
      {"nan", with(total, "nan"), "", "field 'total_s': expected a finite number"},
      {"integer", with(12, "2.5"), "field 'context_switches': expected an integer", ""},
  };
  for (const auto& c : cases) {
    std::string text = rows[0] + "\n" + rows[1] + "\n" + c.row + "\n";
    for (std::size_t i = 3; i < rows.size(); ++i) text += rows[i] + "\n";
    const std::string bad = Write(c.name + ".csv", text);
    const CliRun merge = Cli("merge " + P("a.csv") + " " + bad + " -o " + P(c.name + "_m.csv"));
    if (!c.merge_message.empty()) {
      EXPECT_EQ(merge.code, 2) << c.name << merge.out;
      EXPECT_NE(merge.out.find(bad + ":3: " + c.merge_message), std::string::npos)
          << c.name << merge.out;
      EXPECT_FALSE(fs::exists(P(c.name + "_m.csv"))) << c.name;
    }
    const CliRun sum = Cli("summarize " + bad + " --by scheduler,quantum");
    if (!c.summary_message.empty()) {
      EXPECT_EQ(sum.code, 2) << c.name << sum.out;
      EXPECT_NE(sum.out.find(bad + ":3: " + c.summary_message), std::string::npos)
          << c.name << sum.out;
      EXPECT_EQ(sum.out.find("rows in"), std::string::npos) << c.name << sum.out;
    } else {
      EXPECT_EQ(sum.code, 0) << c.name << sum.out;
    }
  }
  // A metric that is not a column, and grouping lists with their commas.
  const CliRun unknown = Cli("summarize " + P("b.csv") + " --metrics total_s,speed_of_light");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.out.find("no column 'speed_of_light'"), std::string::npos) << unknown.out;
  const CliRun listed = Cli("summarize " + P("b.csv") +
                            " --by scheduler,quantum --metrics "
                            "total_s,flow --format csv");
  ASSERT_EQ(listed.code, 0) << listed.out;
  EXPECT_EQ(listed.out.substr(0, listed.out.find('\n')),
            "scheduler,quantum_s,n,failed,total_s_mean,total_s_sd,total_s_ci95_lo,total_s_ci95_hi,"
            "mean_flow_s_mean,mean_flow_s_sd,mean_flow_s_ci95_lo,mean_flow_s_ci95_hi");
}

TEST_F(SweepCli, OptionAxesThroughSweepMergeRunAndSummarize) {
  const std::string sweep =
      Write("opt.yaml", "name: opt\nbase: " + kSrc + "/experiments/sweeps/base/paper_jobs.yaml\n" +
                            R"(
jobs_switch_cost_s: 20
jitter: {arrival_s: 5}
axes:
  scheduler: [sjf, rr]
  quantum_s: [20, 40]
  preempt_at: [instant, segment_end, gripper_empty]
  rr_new_process: [tail, head]
  seeds: {count: 2}
)");
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("all.csv") + " -q").code, 0);
  const std::string all = Read(P("all.csv"));
  EXPECT_EQ(all.substr(0, all.find('\n')).find(",seed,preempt_at,rr_new_process,outcome,") !=
                std::string::npos,
            true)
      << all.substr(0, 300);
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 1 + 3 * 3 * 2 * 2);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("a.csv") + " --shard 0/2 -q").code, 0);
  ASSERT_EQ(Cli("sweep " + sweep + " -o " + P("b.csv") + " --shard 1/2 -q").code, 0);
  ASSERT_EQ(Cli("merge " + P("a.csv") + " " + P("b.csv") + " -o " + P("m.csv")).code, 0);
  EXPECT_EQ(Read(P("m.csv")), all);
  std::istringstream rows(all);
  std::string header, line;
  std::getline(rows, header);
  for (int n = 0; n < 5; ++n) std::getline(rows, line);  // point 4: seed 0, gripper_empty
  const CliRun r = Cli("run --from-sweep " + sweep + " --point 4 --format row");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, header + "\n" + line + "\n");
  EXPECT_NE(line.find(",gripper_empty,tail,"), std::string::npos) << line;
  const CliRun su = Cli("summarize " + P("all.csv") + " --by preempt_at --format csv");
  ASSERT_EQ(su.code, 0) << su.out;
  EXPECT_NE(su.out.find("\ngripper_empty,12,0,"), std::string::npos) << su.out;
  // A bad value: nothing runs; the message names file, line, field and the accepted names.
  const std::string bad =
      Write("bad.yaml", "base: " + kSrc + "/experiments/sweeps/base/paper_jobs.yaml\n" +
                            "axes:\n  rr_new_process: [tail, middle]\n");
  const CliRun b = Cli("sweep " + bad + " -o " + P("bad.csv"));
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.out.find(bad + ":3"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("'middle'; expected one of tail, head"), std::string::npos) << b.out;
  EXPECT_FALSE(fs::exists(P("bad.csv")));
  // The shipped sweep of the README's plot.
  const CliRun shipped = Cli("sweep " + kSrc + "/experiments/sweeps/preempt_points.yaml -o " +
                             P("pp.csv") + " --points 0:3 -q");
  ASSERT_EQ(shipped.code, 0) << shipped.out;
  const std::string pp = Read(P("pp.csv"));
  EXPECT_NE(pp.find(",rr,20,3 2 1,base,1,1,1,0,segment_end,completed,"), std::string::npos) << pp;
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "no matplotlib";
  // The plot of total time against mean wait, one line per preempt_at, the paper's points.
  Write("table.csv",
        "setting,scheduler,paper_wait_s,paper_total_s\n1,SJF,109.3,1271.0\n1,RR(20),44.4,2164.2\n"
        "1,RR(40),82.2,1825.9\n2,RR(20),17.7,1916.0\n");
  const std::string plot = "/usr/bin/python3 " + kSrc + "/experiments/plot_sweep.py tradeoff " +
                           P("all.csv") + " " + P("t.png") + " --where scheduler=rr --paper " +
                           P("table.csv") + " --data " + P("t.csv") + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(plot.c_str()), 0);
  EXPECT_GT(fs::file_size(P("t.png")), 1000u);
  const std::string data = Read(P("t.csv"));
  EXPECT_EQ(data.substr(0, data.find('\n')), "group,quantum_s,mean_wait_s,total_s,n");
  EXPECT_EQ(std::count(data.begin(), data.end(), '\n'), 1 + 3 * 2);  // 3 lines x 2 quanta
  EXPECT_NE(data.find("\ngripper_empty,40,"), std::string::npos) << data;
}

}  // namespace
}  // namespace robosched::sweep
