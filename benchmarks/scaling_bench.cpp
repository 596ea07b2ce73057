// How the engine's cost grows with the workload: whole episodes of N abstract jobs (parse
// included or not) under RR(0.5 s), SRTF, PS and FCFS, and the same workload on a bare binary
// heap event loop written here as the yardstick. Reported: events/s (ns per event = 1e9 / it); the
// README gives the ratios and the growth exponents.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <deque>
#include <queue>
#include <string>
#include <vector>

#include "robosched/common/random.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched {
namespace {

// The workload: Poisson arrivals with a 6 s mean gap, bursts uniform in 0.5-10.5 s, on a
// millisecond grid (exact in the integer clock); SplitMixRandom (robosched/common/random.hpp).
struct Job {
  std::int64_t arrival_ms, burst_ms;
};

std::vector<Job> Workload(int n, std::uint64_t seed) {
  std::vector<Job> jobs;
  std::int64_t t = 0;
  SplitMixRandom rng(seed);
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform01();
    jobs.push_back({t, 500 + static_cast<std::int64_t>(rng.BelowByModulo(10001))});
    t += static_cast<std::int64_t>(std::llround(-std::log1p(-u) * 6000.0));
  }
  return jobs;
}

std::string JobsYaml(const std::vector<Job>& jobs, const std::string& scheduler) {
  std::string y = fmt::format("name: jobs\nscheduler: {}\nquantum_s: 0.5\njobs:\n", scheduler);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    y += fmt::format("  - {{id: j{}, arrival_s: {}.{:03}, burst_s: {}.{:03}, priority: {}}}\n", i,
                     jobs[i].arrival_ms / 1000, jobs[i].arrival_ms % 1000, jobs[i].burst_ms / 1000,
                     jobs[i].burst_ms % 1000, i % 4);
  }
  return y;
}

const char* const kPolicies[] = {"rr", "srtf", "ps", "fcfs"};

// A whole episode in the simulator (the scenario parsed once, outside the timing).
void BM_JobsEpisode(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string policy_name = kPolicies[state.range(1)];
  const Scenario sc = ParseScenario(JobsYaml(Workload(n, 42), policy_name), "jobs.yaml", ".");
  const auto policy = MakePolicy(policy_name, 0.5);
  std::size_t events = 0;
  for (auto _ : state) {
    const RunResult r = Simulate(sc, *policy);
    events = r.events;
    benchmark::DoNotOptimize(r.total);
  }
  state.SetLabel(policy->name());
  state.counters["events"] = static_cast<double>(events);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(events) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_JobsEpisode)
    ->ArgsProduct({{1000, 10000, 100000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Parsing a scenario of N jobs.
void BM_JobsParse(benchmark::State& state) {
  const std::string text = JobsYaml(Workload(static_cast<int>(state.range(0)), 42), "rr");
  for (auto _ : state) {
    const Scenario sc = ParseScenario(text, "jobs.yaml", ".");
    benchmark::DoNotOptimize(sc.behaviors.size());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(text.size()) * state.iterations());
}
BENCHMARK(BM_JobsParse)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);

// The yardstick: RR(0.5 s) over the same jobs on a std::priority_queue of (time, sequence)
// events and a FIFO ready queue, zero switch cost, nothing else.
void BM_BareHeapRoundRobin(benchmark::State& state) {
  const std::vector<Job> jobs = Workload(static_cast<int>(state.range(0)), 42);
  constexpr std::int64_t kQuantum = 500'000'000;
  std::size_t events = 0;
  for (auto _ : state) {
    struct Ev {
      std::int64_t t;
      std::uint64_t seq;
      int kind, job;  // 0 arrival, 1 slice end
      bool operator>(const Ev& o) const { return t != o.t ? t > o.t : seq > o.seq; }
    };
    std::priority_queue<Ev, std::vector<Ev>, std::greater<>> q;
    std::uint64_t seq = 0;
    for (std::size_t i = 0; i < jobs.size(); ++i)
      q.push({jobs[i].arrival_ms * 1'000'000, seq++, 0, static_cast<int>(i)});
    std::vector<std::int64_t> left(jobs.size());
    for (std::size_t i = 0; i < jobs.size(); ++i) left[i] = jobs[i].burst_ms * 1'000'000;
    std::deque<int> ready;
    int running = -1;
    std::int64_t flow = 0;
    events = 0;
    auto start = [&](std::int64_t now) {
      if (running >= 0 || ready.empty()) return;
      running = ready.front();
      ready.pop_front();
      const std::int64_t run = std::min(kQuantum, left[static_cast<std::size_t>(running)]);
      q.push({now + run, seq++, 1, running});
    };
    while (!q.empty()) {
      const Ev e = q.top();
      q.pop();
      ++events;
      const auto j = static_cast<std::size_t>(e.job);
      if (e.kind == 0) {
        ready.push_back(e.job);
      } else {
        left[j] -= std::min(kQuantum, left[j]);
        running = -1;
        if (left[j] == 0) {
          flow += e.t - jobs[j].arrival_ms * 1'000'000;
        } else {
          ready.push_back(e.job);
        }
      }
      start(e.t);
    }
    benchmark::DoNotOptimize(flow);
  }
  state.counters["events"] = static_cast<double>(events);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(events) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BareHeapRoundRobin)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robosched

BENCHMARK_MAIN();
