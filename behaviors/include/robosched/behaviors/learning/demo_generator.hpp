#pragma once
/// @file demo_generator.hpp
/// Synthetic, human-like kinesthetic demonstrations of pick-and-place tasks (seeded,
/// reproducible on every platform): minimum-jerk reach, approach, grasp, lift, transfer
/// (straight, arched or spiral), place, release, retreat and return home, with hand tremor and
/// uneven sample times. All lengths in metres, times in seconds, angles in radians.

#include <cstdint>
#include <string>
#include <vector>

#include "robosched/behaviors/learning/demonstration_io.hpp"

namespace robosched::learning {

enum class TransferShape { kStraight, kArched, kSpiral };

/// Generator parameters; the defaults are the ones the shipped demos use.
struct DemoParams {
  double sample_period_s = 0.01;       ///< Nominal period (~100 Hz).
  double period_jitter = 0.3;          ///< Each period is nominal * (1 +- jitter), uniform.
  double dropout_probability = 0.02;   ///< Chance that a sample is missing (gap of 2 periods).
  double tremor_amplitude_m = 0.0004;  ///< Physiological tremor (8-12 Hz), per axis.
  double tremor_rotation_rad = 0.003;  ///< Orientation tremor amplitude.
  double sensor_noise_m = 0.0001;      ///< White measurement noise (std dev), per axis.
  double mean_speed_m_s = 0.16;        ///< Average speed of reaches and transfers.
  double pregrasp_height_m = 0.12;     ///< Approach starts this far above the grasp point.
  double lift_height_m = 0.12;         ///< Lift above the grasp point (object clears bin rims).
  double preplace_height_m = 0.18;     ///< Above the bin centre before placing.
  double place_clearance_m = 0.01;     ///< Object bottom above the bin rim when released.
  double arch_height_m = 0.05;         ///< Extra height in the middle of an arched transfer.
  double spiral_radius_m = 0.03;       ///< Peak radius of a spiral transfer.
  double spiral_turns = 1.5;           ///< Turns of a spiral transfer.
  double reach_curvature_m = 0.02;     ///< Max sideways bow of a reach (random sign, size).
  double dwell_s = 0.6;                ///< Rest at home at start and end.
  double grasp_dwell_s = 0.6;          ///< Pause while closing the gripper.
  double release_dwell_s = 0.5;        ///< Pause while opening the gripper.
  /// Return to the start pose at the end. Off by default: a demonstration ends with the detach
  /// motion above the bin (the paper's last segment), so the next task starts with a move.
  bool return_home = false;
  double detach_height_m = 0.22;  ///< Height of the detach motion above the bin centre.
};

/// One pick-and-place task: grasp `object`, put it into `bin`; both must be in the scene.
struct DemoTask {
  std::string name;
  Scene scene;
  std::string object_id;
  std::string bin_id;
  TransferShape shape = TransferShape::kArched;
};

/// The TCP home / start pose (0.40, 0, 0.40), pointing down: (w, x, y, z) = (0, 1, 0, 0).
Pose DefaultHomePose();

/// A kinesthetic-style demonstration of the task.
Trajectory GenerateDemo(const DemoTask& task, const DemoParams& params, std::uint64_t seed);

/// The three tasks of the default scenario: pick_red (cube -> red bin, arched transfer),
/// pick_green (cylinder -> green bin, straight), pick_blue (box -> blue bin, spiral).
std::vector<DemoTask> DefaultDemoTasks();

/// Default seed of the shipped demos; task i uses seed + i.
inline constexpr std::uint64_t kDefaultDemoSeed = 20240611;

/// Writes `<dir>/<task>/demo.csv` and `<dir>/<task>/scene.yaml` for the default tasks
/// (creates the folders). Returns the task names.
std::vector<std::string> WriteDefaultDemos(const std::string& dir,
                                           std::uint64_t seed = kDefaultDemoSeed,
                                           const DemoParams& params = {});

}  // namespace robosched::learning
