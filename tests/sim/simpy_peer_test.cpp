// The peer yardstick of the engine-scaling figures, benchmarks/python/simpy_rr.py (a SimPy
// model of round robin over abstract jobs), against the simulator on the same job list: every
// job's turnaround, and so the mean, must agree to the nanosecond. The jobs lie on a grid of
// 0.25 s with a 0.5 s slice, so arrivals, completions and slice expiries often share an
// instant (the tie rules); some are off the grid by odd milliseconds.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "robosched/common/random.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using robosched::Random;
using testing::TempDir;

constexpr const char* kPython = "/usr/bin/python3";  // Debian's, where python3-simpy lives

std::string JobsYaml(Random& rng, int n) {
  std::string y = "name: peer\nscheduler: rr\nquantum_s: 0.5\njobs:\n";
  std::int64_t t = 0;
  for (int i = 0; i < n; ++i) {
    std::int64_t burst = 250 * rng.UniformInt(1, 24);
    if (rng.Chance(0.2)) burst += rng.UniformInt(1, 249);
    y += fmt::format("  - {{id: j{}, arrival_s: {}.{:03}, burst_s: {}.{:03}}}\n", i, t / 1000,
                     t % 1000, burst / 1000, burst % 1000);
    t += 250 * rng.UniformInt(0, 14) + (rng.Chance(0.1) ? rng.UniformInt(1, 249) : 0);
  }
  return y;
}

// Runs a command and returns what it printed.
std::string Output(const std::string& cmd) { return testing::RunCommand(cmd).first; }

TEST(SimpyPeer, SameTurnaroundsAsTheSimPyModel) {
  if (std::system((std::string(kPython) + " -c 'import SimPy.Simulation' 2>/dev/null").c_str()) !=
      0) {
    GTEST_SKIP() << kPython << " with SimPy (Debian python3-simpy) is not available";
  }
  const std::string script =
      (testing::SourceDir() / "benchmarks" / "python" / "simpy_rr.py").string();
  TempDir dir;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    Random rng(seed);
    const std::string file = dir.Write("jobs.yaml", JobsYaml(rng, 500));
    const Scenario sc = ParseScenario(testing::ReadText(file), file, dir.path().string());
    const auto policy = MakePolicy("rr", 0.5);
    const RunResult r = Simulate(sc, *policy);
    ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
    std::map<std::string, std::int64_t> ours;
    std::int64_t sum = 0;
    for (const auto& p : r.processes) {
      ours[p.behavior] = p.flow().ns();
      sum += p.flow().ns();
    }

    std::istringstream peer(
        Output(std::string(kPython) + " " + script + " " + file + " --quantum 0.5 --per-job"));
    std::string line;
    ASSERT_TRUE(std::getline(peer, line));
    const std::string key = "\"sum_turnaround_ns\": ";
    const auto at = line.find(key);
    ASSERT_NE(at, std::string::npos) << line;
    EXPECT_EQ(std::stoll(line.substr(at + key.size())), sum) << "mean turnaround differs";
    std::size_t jobs = 0;
    std::string word, id;
    std::int64_t flow = 0;
    while (peer >> word >> id >> flow) {
      ASSERT_EQ(word, "job");
      ASSERT_TRUE(ours.count(id)) << id;
      EXPECT_EQ(ours[id], flow) << id;
      ++jobs;
    }
    EXPECT_EQ(jobs, ours.size());
  }
}

}  // namespace
}  // namespace robosched
