// Fuzz target: scenario YAML through ParseScenario (docs/scenario-format.md).
#include <string>

#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/sim/scenario.hpp"
#include "targets.hpp"

namespace robosched::fuzz {

Outcome FuzzScenarioYaml(std::string_view bytes) {
  // Relative paths (behavior files, demonstration folders, the URDF) resolve from the seeds'
  // folder, as LoadScenario resolves them from the file's: the seeds name the short behaviors
  // of the behavior corpus (learning from a demonstration takes 0.1 s per input).
  static const std::string base_dir =
      std::string(ROBOSCHED_SOURCE_DIR) + "/tests/fuzz/corpus/scenario";
  try {
    const Scenario scenario = ParseScenario(std::string(bytes), "fuzz.yaml", base_dir);
    for (const ScenarioBehavior& b : scenario.behaviors) {
      if (!b.behavior) BrokenPromise("scenario", "an accepted scenario has a null behavior");
    }
    return Outcome::kAccepted;
  } catch (const InputError&) {
    return Outcome::kRefused;
  }
}

}  // namespace robosched::fuzz
