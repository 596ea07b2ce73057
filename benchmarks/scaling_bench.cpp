// How the engine's cost grows with the workload: whole episodes of N abstract jobs (parse
// included or not) under RR(0.5 s), SRTF, PS and FCFS, the same workload on a bare binary heap
// event loop written here as the yardstick, and pick-and-place episodes of N objects (the
// shipped pick_red and pick_blue behaviors, simulated without planning). Reported: events/s,
// seconds per event, and for pick-and-place the heap's peak and allocations per object; the
// README gives the ratios and the growth exponents.
//
// `bench_scaling --write_jobs=FILE [--jobs=N]` writes the RR job list of BM_JobsEpisode (N jobs,
// default 20000) as a scenario and exits: the SimPy yardstick (benchmarks/python) reads it.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <malloc.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <new>
#include <queue>
#include <string>
#include <string_view>
#include <vector>

#include "robosched/common/allocator_tuning.hpp"
#include "robosched/common/random.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

// ---- heap accounting: every allocation of the process, so that an episode's peak heap and
// allocation count can be read around it (single-threaded benchmarks).
namespace heap {
std::size_t live = 0, peak = 0, allocations = 0;
}  // namespace heap

void* operator new(std::size_t n) {
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  heap::live += malloc_usable_size(p);
  if (heap::live > heap::peak) heap::peak = heap::live;
  ++heap::allocations;
  return p;
}
void operator delete(void* p) noexcept {
  if (p == nullptr) return;
  heap::live -= malloc_usable_size(p);
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }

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
  state.counters["s_per_event"] =
      benchmark::Counter(static_cast<double>(events) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_JobsEpisode)
    ->ArgsProduct({{1000, 10000, 100000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// ---- pick-and-place ----------------------------------------------------------------------
// N objects, alternately red cubes (pick_red, priority 2) and blue boxes (pick_blue, priority 1,
// preempting), on a table in front of the robot, arriving one by one (Poisson, 120 s mean gap:
// about the time a pick takes) under PS; a deploy area of two slots for the preempted cubes.
std::string PickPlaceYaml(int n, std::uint64_t seed) {
  std::string y =
      "name: pick_place_scaling\n"
      "robot:\n"
      "  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}\n"
      "  linear_speed_m_per_s: 0.01\n"
      "  angular_speed_rad_per_s: 0.5\n"
      "  grasp_s: 2.0\n"
      "  release_s: 2.0\n"
      "deploy_areas:\n"
      "  - {id: deploy, pose: {position: [0.25, -0.05, 0.025]}, slots: 2, pitch_m: 0.08}\n"
      "behaviors:\n"
      "  - {file: pick_red.yaml, priority: 2}\n"
      "  - {file: pick_blue.yaml, priority: 1}\n"
      "scheduler: ps\n"
      "objects:\n"
      "  - {id: bin_red, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, 0.52, 0.04]}, "
      "features: {color: red}}\n"
      "  - {id: bin_blue, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, -0.52, "
      "0.04]}, features: {color: blue}}\n";
  std::int64_t t_ms = 0;
  SplitMixRandom rng(seed);
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform01();
    const std::int64_t x_mm = 380 + static_cast<std::int64_t>(rng.BelowByModulo(161));
    const std::int64_t y_mm = -200 + static_cast<std::int64_t>(rng.BelowByModulo(401));
    const bool red = i % 2 == 0;
    y += fmt::format(
        "  - {{id: {}_{}, type: {}, size: [0.05, 0.05, 0.05], pose: {{position: [{}.{:03}, "
        "{}{}.{:03}, 0.025]}}, features: {{color: {}}}, arrival_s: {}.{:03}}}\n",
        red ? "cube_red" : "box_blue", i, red ? "cube" : "box", x_mm / 1000, x_mm % 1000,
        y_mm < 0 ? "-" : "", std::abs(y_mm) / 1000, std::abs(y_mm) % 1000, red ? "red" : "blue",
        t_ms / 1000, t_ms % 1000);
    t_ms += static_cast<std::int64_t>(std::llround(-std::log1p(-u) * 120000.0));
  }
  return y;
}

void BM_PickPlaceEpisode(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string dir = std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/behaviors";
  const Scenario sc = ParseScenario(PickPlaceYaml(n, 7), "pick_place.yaml", dir);
  const auto policy = MakePolicy("ps");
  std::size_t events = 0, peak = 0, allocations = 0, finished = 0;
  for (auto _ : state) {
    const std::size_t live0 = heap::live, allocations0 = heap::allocations;
    heap::peak = live0;
    const RunResult r = Simulate(sc, *policy);
    peak = heap::peak - live0;
    allocations = heap::allocations - allocations0;
    events = r.events;
    finished = 0;
    for (const auto& p : r.processes) finished += p.finished ? 1 : 0;
    if (r.outcome != RunOutcome::kCompleted || finished != static_cast<std::size_t>(n)) {
      state.SkipWithError("the episode did not complete every object");
      return;
    }
    benchmark::DoNotOptimize(r.total);
  }
  state.counters["events"] = static_cast<double>(events);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(events) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["s_per_object"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["peak_heap_B_per_object"] = static_cast<double>(peak) / n;
  state.counters["allocs_per_object"] = static_cast<double>(allocations) / n;
}
BENCHMARK(BM_PickPlaceEpisode)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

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

// --write_jobs=FILE [--jobs=N]: the job list of BM_JobsEpisode under RR(0.5 s), as a scenario.
int WriteJobs(int argc, char** argv) {
  std::string file;
  int n = 20000;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a.starts_with("--write_jobs=")) file = a.substr(13);
    if (a.starts_with("--jobs=")) n = std::atoi(argv[i] + 7);
  }
  if (file.empty()) return -1;
  if (n <= 0) {
    fmt::print(stderr, "bench_scaling: --jobs wants a count > 0\n");
    return 2;
  }
  std::ofstream out(file, std::ios::binary);
  out << JobsYaml(Workload(n, 42), "rr");
  if (!out) {
    fmt::print(stderr, "bench_scaling: cannot write {}\n", file);
    return 2;
  }
  return 0;
}

}  // namespace
}  // namespace robosched

int main(int argc, char** argv) {
  // The allocator settings of the robosched command line (so the episodes cost what a run does).
  robosched::TuneAllocatorOrReexec(argv);
  if (const int written = robosched::WriteJobs(argc, argv); written >= 0) return written;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
