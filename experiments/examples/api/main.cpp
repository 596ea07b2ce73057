// Load a scenario, simulate it under SJF and print the run's totals (docs/library.md).
#include <cstdio>
#include <exception>

#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/sim_time.hpp"
#include "robosched/sim/simulator.hpp"
#include "robosched/version.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENARIO.yaml\n", argv[0]);
    return 2;
  }
  try {
    const robosched::Scenario scenario = robosched::LoadScenario(argv[1]);
    const auto sjf = robosched::MakePolicy("sjf", scenario.quantum_s);
    const robosched::RunResult r = robosched::Simulate(scenario, *sjf);
    // FormatSeconds: the CLI's exact decimal seconds (integer nanoseconds underneath).
    std::printf("robosched %s, scheduler %s\ntotal_s %s\nswitches %d\n", robosched::kVersion,
                r.scheduler.c_str(), robosched::FormatSeconds(r.total).c_str(),
                r.context_switches());
    return r.outcome == robosched::RunOutcome::kCompleted ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
