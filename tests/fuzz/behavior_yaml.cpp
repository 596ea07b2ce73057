// Fuzz target: behavior YAML through ParseBehavior (docs/behavior-format.md).
#include <string>

#include "robosched/behaviors/behavior_io.hpp"
#include "targets.hpp"

namespace robosched::fuzz {

Outcome FuzzBehaviorYaml(std::string_view bytes) {
  std::string saved;
  try {
    saved = SaveBehavior(ParseBehavior(std::string(bytes), "fuzz.yaml"));
  } catch (const InputError&) {
    return Outcome::kRefused;
  }
  // behavior_io.hpp: loading what SaveBehavior wrote reproduces the behavior, so saving the
  // reloaded behavior gives the same text.
  std::string again;
  try {
    again = SaveBehavior(ParseBehavior(saved, "saved.yaml"));
  } catch (const InputError& e) {
    BrokenPromise("behavior", (std::string("a saved behavior is refused: ") + e.what()).c_str());
  }
  if (again != saved) BrokenPromise("behavior", "save -> parse -> save changes the text");
  return Outcome::kAccepted;
}

}  // namespace robosched::fuzz
