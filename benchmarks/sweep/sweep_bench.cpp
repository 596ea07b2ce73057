// Sweep throughput: one point (Params + Build + Simulate + Row) in the abstract jobs model
// and in the geometric model, the parts of a jobs-model point, and whole runs of the ordered
// worker pool on 1 and 2 threads.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <string>
#include <thread>
#include <vector>

#include "robosched/common/random.hpp"
#include "robosched/sweep/results.hpp"
#include "robosched/sweep/runner.hpp"
#include "robosched/sweep/sweep.hpp"

namespace robosched::sweep {
namespace {

const std::string kSweeps = std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/sweeps/";

const Sweep& Jobs() {
  static const auto s = Sweep::Load(kSweeps + "paper_jobs.yaml");
  return *s;
}
const Sweep& Geometric() {
  static const auto s = Sweep::Load(kSweeps + "paper.yaml");
  return *s;
}

/// One point at a time on one core, cycling through the sweep's points with a stride that
/// visits every scheduler configuration evenly.
void PointLoop(benchmark::State& state, const Sweep& s) {
  std::uint64_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.RunRow(i % s.size()));
    i += 7919;  // a prime: walks all axes
  }
  state.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_SweepPointJobs(benchmark::State& state) { PointLoop(state, Jobs()); }
BENCHMARK(BM_SweepPointJobs)->Unit(benchmark::kMicrosecond);

void BM_SweepPointGeometric(benchmark::State& state) { PointLoop(state, Geometric()); }
BENCHMARK(BM_SweepPointGeometric)->Unit(benchmark::kMicrosecond);

/// The parts of a jobs-model point as the sweep's workers run them (one Episode reused per
/// worker): Params + Build, Simulate, Row. Their points_per_s show where a point's time goes.
void BM_SweepPartsJobs(benchmark::State& state) {
  const Sweep& s = Jobs();
  const auto part = state.range(0);
  Episode ep;
  std::vector<PointParams> params;
  std::vector<RunResult> results;
  for (std::uint64_t i = 0, k = 0; k < 64; ++k, i += 7919) {
    params.push_back(s.Params(i % s.size()));
    s.Build(params.back(), ep);
    SimOptions opt;
    opt.motion = ep.motion.get();
    results.push_back(Simulate(ep.scenario, *ep.policy, opt));
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const PointParams& p = params[k % params.size()];
    if (part == 0) {
      s.Build(s.Params(p.index), ep);
      benchmark::DoNotOptimize(ep.policy);
    } else if (part == 1) {
      s.Build(p, ep);  // outside the timing would need PauseTiming (costlier than a Build)
      SimOptions opt;
      opt.motion = ep.motion.get();
      benchmark::DoNotOptimize(Simulate(ep.scenario, *ep.policy, opt));
    } else {
      benchmark::DoNotOptimize(Sweep::Row(p, results[k % results.size()]));
    }
    ++k;
  }
  state.SetLabel(part == 0 ? "params+build" : part == 1 ? "build+simulate" : "row");
  state.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SweepPartsJobs)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

/// The paper episode alone in the jobs model: SJF, six jobs, no jitter.
void BM_PaperEpisodeJobs(benchmark::State& state) {
  static const auto s = [] {
    const Sweep& j = Jobs();
    std::uint64_t i = 0;
    while (j.Params(i).scheduler != "sjf") ++i;
    return i;
  }();
  for (auto _ : state) benchmark::DoNotOptimize(Jobs().Run(s));
  state.counters["episodes_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperEpisodeJobs)->Unit(benchmark::kMicrosecond);

/// A whole run of `points` jobs-model points on `threads` workers, rows dropped.
void BM_SweepRunJobs(benchmark::State& state) {
  const auto threads = static_cast<int>(state.range(0));
  const auto points = static_cast<std::uint64_t>(state.range(1));
  MpiSession mpi;
  for (auto _ : state) {
    NullSink sink;
    RunOptions opt;
    opt.jobs = threads;
    opt.selection = {0, points, 0, 1};
    opt.progress = false;
    benchmark::DoNotOptimize(RunSweep(Jobs(), opt, &sink, mpi));
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * points), benchmark::Counter::kIsRate);
  state.counters["max_rss_MB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_SweepRunJobs)
    ->Args({1, 20000})
    ->Args({2, 20000})
    ->Args({2, 60000})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

/// Reference: a trivially parallel loop on 1 and 2 threads. Its speed-up is what the machine
/// offers at the moment (other load shares the cores); compare BM_SweepRunJobs with it.
void BM_ParallelReference(benchmark::State& state) {
  const auto threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([] {
        std::uint64_t x = 1;
        for (int k = 0; k < 50'000'000; ++k) x = SplitMix64(x);
        benchmark::DoNotOptimize(x);
      });
    }
    for (auto& t : pool) t.join();
  }
  state.counters["loops_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * static_cast<std::uint64_t>(threads)),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParallelReference)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace robosched::sweep
BENCHMARK_MAIN();
