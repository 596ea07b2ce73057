#pragma once
/// @file demo_import.hpp
/// Importers of recorded demonstrations into the project's trajectory CSV (docs/learning.md,
/// "Importing recorded demonstrations"): a rosbag-free ROS-style pose CSV and keyframe lists
/// interpolated at a given rate. The quaternion order is always stated by the caller.

#include <string>

#include "robosched/behaviors/trajectory.hpp"

namespace robosched::learning {

/// Order of the four quaternion columns in an imported file.
enum class QuaternionOrder { kXyzw, kWxyz };

/// Interpolation between keyframes.
enum class KeyframeInterpolation { kLinear, kMinimumJerk };

/// ROS-style CSV: a header row naming the columns; `time_column` (seconds times
/// `time_scale_s`, e.g. 1e-9 for nanosecond stamps), x, y, z (m) and the four quaternion columns
/// immediately after z in the order `order`; an optional `gripper` column in [0, 1] (else 0).
/// Other columns are ignored. Times are shifted so that the first sample is at 0 and must be
/// strictly increasing. When the header names the quaternion columns (qx/qy/qz/qw or
/// *.x/*.y/*.z/*.w), they must agree with `order`. Throws InputError (file, line, column).
Trajectory ParseRosPoseCsv(const std::string& text, const std::string& source,
                           QuaternionOrder order, const std::string& time_column = "time",
                           double time_scale_s = 1.0);

/// Keyframe CSV: header `t,x,y,z,q1,q2,q3,q4,gripper` (q1..q4 in `order`), one keyframe per
/// row, times strictly increasing (s). Sampled at `rate_hz` from the first to the last keyframe
/// (the last keyframe always included). Between keyframes the position moves on the straight
/// line, the orientation by slerp, with progress s(tau) = tau (linear) or 10 tau^3 - 15 tau^4 +
/// 6 tau^5 (minimum jerk, rest to rest at every keyframe); the gripper keeps the value of the
/// keyframe before. Throws InputError (file, line, column).
Trajectory ParseKeyframeCsv(const std::string& text, const std::string& source,
                            QuaternionOrder order, KeyframeInterpolation interpolation,
                            double rate_hz);

}  // namespace robosched::learning
