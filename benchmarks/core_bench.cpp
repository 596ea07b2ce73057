// Benchmarks of the core: process status (Eq. 1/2), the event engine, paper episodes.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "robosched/common/random.hpp"
#include "robosched/scheduler/kernel.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/event_queue.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched {
namespace {

// Status evaluation: P processes, each with a transition of 3 conditions (a cube of its colour,
// the arm, the gripper), over R resources of 4 colours; the arm is held by process 0.
void BM_StatusEvaluation(benchmark::State& state) {
  const int processes = static_cast<int>(state.range(0));
  const int resources = static_cast<int>(state.range(1));
  std::vector<Resource> res;
  Resource arm;
  arm.id = "arm";
  arm.type = "arm";
  arm.preemptive = true;
  Resource gripper = arm;
  gripper.id = "gripper";
  gripper.type = "gripper";
  res.push_back(arm);
  res.push_back(gripper);
  const char* colours[] = {"red", "green", "blue", "yellow"};
  for (int i = 0; i < resources; ++i) {
    Resource r;
    r.id = "cube" + std::to_string(i);
    r.type = "cube";
    r.features["color"] = std::string(colours[i % 4]);
    res.push_back(r);
  }
  std::vector<ProcessId> owners(res.size(), kNoProcess);
  owners[0] = 0;
  owners[1] = 0;
  for (std::size_t i = 2; i < res.size(); i += 3) owners[i] = static_cast<ProcessId>(i % processes);
  std::vector<std::vector<Condition>> conds(static_cast<std::size_t>(processes));
  for (int p = 0; p < processes; ++p) {
    Condition cube;
    cube.type = "cube";
    cube.features.push_back(
        {"color", FeatureRequirement::Op::kEquals, std::string(colours[p % 4]), 0, 0, {}});
    Condition a;
    a.type = "arm";
    Condition g;
    g.type = "gripper";
    conds[static_cast<std::size_t>(p)] = {cube, a, g};
  }
  const std::map<std::string, ResourceIndex> bindings;
  StatusWorkspace ws;
  const ResourceView view{res, owners};
  for (auto _ : state) {
    int ready = 0;
    for (int p = 0; p < processes; ++p) {
      ready +=
          CheckConditions(conds[static_cast<std::size_t>(p)], bindings, p, view, ws).ready ? 1 : 0;
    }
    benchmark::DoNotOptimize(ready);
  }
  state.SetItemsProcessed(state.iterations() * processes);
  state.counters["evaluations_per_s"] = benchmark::Counter(
      static_cast<double>(processes), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StatusEvaluation)->Args({10, 20})->Args({100, 200})->Args({1000, 1000});

// Event engine: hold model with N pending events; each iteration pops the earliest and pushes
// one at a pseudo-random later time (the classic priority-queue benchmark).
void BM_EventEngine(benchmark::State& state) {
  const auto pending = static_cast<std::size_t>(state.range(0));
  EventQueue<std::uint32_t> q;
  q.Reserve(pending + 1);
  Random rng(42);
  for (std::size_t i = 0; i < pending; ++i)
    q.Push(SimTime::Nanoseconds(static_cast<std::int64_t>(rng.BelowByModulo(1000000))), 0);
  std::uint64_t x = 88172645463325252ULL;
  for (auto _ : state) {
    auto e = q.Pop();
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    q.Push(e.time + SimTime::Nanoseconds(static_cast<std::int64_t>(x % 1000000)), e.payload + 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EventEngine)->Arg(10)->Arg(100)->Arg(1000)->Arg(100000);

Scenario Load(const char* name) {
  return LoadScenario(std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/scenarios/" + name);
}

// One episode of Setting 1 under SJF with the straight-line (abstract cost) motion model.
void BM_PaperEpisode(benchmark::State& state) {
  const Scenario sc = Load(state.range(0) == 1 ? "paper_setting1.yaml" : "paper_setting2.yaml");
  const auto policy = MakePolicy(state.range(1) == 0 ? "sjf" : "rr", 20.0);
  for (auto _ : state) {
    RunResult r = Simulate(sc, *policy);
    benchmark::DoNotOptimize(r.total);
  }
  state.SetLabel(fmt::format("setting {} {}", state.range(0), policy->name()));
}
BENCHMARK(BM_PaperEpisode)->Args({1, 0})->Args({1, 1})->Args({2, 0})->Unit(benchmark::kMicrosecond);

// The whole table: 2 settings x 7 schedulers.
void BM_PaperTable(benchmark::State& state) {
  const Scenario s1 = Load("paper_setting1.yaml");
  const Scenario s2 = Load("paper_setting2.yaml");
  const std::pair<const char*, double> rows[] = {{"ps", 0},  {"sjf", 0}, {"rr", 20}, {"rr", 40},
                                                 {"rr", 60}, {"rr", 80}, {"rr", 160}};
  for (auto _ : state) {
    for (const Scenario* s : {&s1, &s2}) {
      for (const auto& [name, q] : rows) {
        RunResult r = Simulate(*s, *MakePolicy(name, q));
        benchmark::DoNotOptimize(r.total);
      }
    }
  }
}
BENCHMARK(BM_PaperTable)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robosched

BENCHMARK_MAIN();
