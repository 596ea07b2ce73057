#pragma once
// Helpers shared by the single-shot learning tests.
#include <string>

#include "robosched/behaviors/learning/demonstration_io.hpp"

namespace robosched::learning::testing {

inline std::string DemoDir(const std::string& task) {
  return std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/demos/" + task;
}
inline Trajectory DemoTrajectory(const std::string& task) {
  return LoadTrajectoryCsv(DemoDir(task) + "/demo.csv");
}
inline Scene DemoScene(const std::string& task) { return LoadScene(DemoDir(task) + "/scene.yaml"); }

}  // namespace robosched::learning::testing
