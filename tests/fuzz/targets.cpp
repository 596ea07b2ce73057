// The registry of parser fuzz targets and the shared failure path.
#include "targets.hpp"

#include <cstdio>
#include <cstdlib>

namespace robosched::fuzz {

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {
      {"scenario", &FuzzScenarioYaml, 16384}, {"behavior", &FuzzBehaviorYaml, 32768},
      {"demo_csv", &FuzzDemoCsv, 8192},       {"urdf", &FuzzUrdf, 16384},
      {"protocol", &FuzzProtocolLine, 4096},  {"journal", &FuzzJournal, 4096},
  };
  return targets;
}

void BrokenPromise(const char* target, const char* what) {
  std::fprintf(stderr, "robosched fuzz %s: broken promise: %s\n", target, what);
  std::fflush(stderr);
  std::abort();
}

}  // namespace robosched::fuzz
