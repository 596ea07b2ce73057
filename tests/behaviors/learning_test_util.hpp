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

/// The hard case as keyframes (t, x, y, z, quaternion w x y z, gripper; docs/learning.md): home,
/// above the cube, grasp, lift, above the bin, lower, release, detach; one orientation
/// throughout. Cube at (0.42, 0.15, 0.025), bin at (0.42, 0.52, 0.04).
inline constexpr const char* kHardCaseKeyframes =
    "t,x,y,z,q1,q2,q3,q4,gripper\n"
    "0,0.4,0,0.4,0,1,0,0,0\n"
    "3,0.42,0.15,0.145,0,1,0,0,0\n"
    "4.5,0.42,0.15,0.025,0,1,0,0,0\n"
    "5.1,0.42,0.15,0.025,0,1,0,0,1\n"
    "6.6,0.42,0.15,0.145,0,1,0,0,1\n"
    "9,0.42,0.52,0.22,0,1,0,0,1\n"
    "10.5,0.42,0.52,0.115,0,1,0,0,1\n"
    "11,0.42,0.52,0.115,0,1,0,0,0\n"
    "12.5,0.42,0.52,0.26,0,1,0,0,0\n";

}  // namespace robosched::learning::testing
