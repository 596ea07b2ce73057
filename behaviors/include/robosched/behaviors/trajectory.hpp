#pragma once
/// @file trajectory.hpp
/// Tool-centre-point trajectories: timed 6D samples with a gripper state.

#include <vector>

#include "robosched/behaviors/pose.hpp"

namespace robosched {

/// One sample of a TCP trajectory. Times in seconds from the start of the trajectory.
struct TrajectorySample {
  double t_s = 0.0;
  Pose pose;
  double gripper = 0.0;  ///< 0 = open, 1 = closed.
};

/// A sequence of samples with non-decreasing times. Copyable value.
struct Trajectory {
  std::vector<TrajectorySample> samples;

  bool empty() const { return samples.empty(); }
  std::size_t size() const { return samples.size(); }
  /// Sum of the translation steps between consecutive samples, metres.
  double PathLength() const;
  /// Sum of the rotation steps between consecutive samples, radians.
  double RotationLength() const;
  /// Time of the last sample minus the first, seconds.
  double Duration() const;
};

}  // namespace robosched
