#pragma once
/// @file demonstration_io.hpp
/// Demonstration input and trajectory files for single-shot learning (docs/learning.md).
///
/// Trajectory CSV (every trajectory robosched writes uses the same format):
///   t,x,y,z,qw,qx,qy,qz,gripper
///   0,0.4,0,0.4,0,1,0,0,0
/// t in seconds (strictly increasing, uneven rate allowed), x/y/z in metres (world frame),
/// a unit quaternion (w, x, y, z), gripper 0 = open, 1 = closed (values in [0, 1]).
///
/// Scene YAML:
///   tcp_start: {position: [x, y, z], orientation: [qw, qx, qy, qz]}
///   tcp_hull_radius_m: 0.05        # optional: d_max of the initial-TCP (arm) frame
///   objects:
///     - id: cube_red
///       type: cube
///       size: [0.05, 0.05, 0.05]
///       pose: {position: [x, y, z], orientation: [qw, qx, qy, qz]}
///       features: {color: red}
///       hull_radius_m: 0.12          # optional d_max; default DefaultHullRadius(size)

#include <string>
#include <vector>

#include "robosched/behaviors/resource.hpp"
#include "robosched/behaviors/trajectory.hpp"
#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::learning {

/// Default d_max of the initial-TCP (arm) frame, metres.
inline constexpr double kDefaultTcpHullRadiusM = 0.05;
/// Margin added to half the bounding-box diagonal for the default object hull, metres.
inline constexpr double kDefaultHullMarginM = 0.05;
/// A quaternion whose norm differs from 1 by more than this is normalised with a warning.
inline constexpr double kQuaternionNormTolerance = 1e-6;

/// One object of a demonstration or reproduction scene.
struct SceneObject {
  Resource resource;     ///< id, type, size, pose, features (kind: scene object).
  double hull_radius_m;  ///< d_max of the object's frame, metres.
};

/// The scene of a demonstration (or a new scene to generalize to).
struct Scene {
  Pose tcp_start;  ///< Initial TCP pose: the frame of the `arm` resource.
  double tcp_hull_radius_m = kDefaultTcpHullRadiusM;
  std::vector<SceneObject> objects;

  /// The object with this id, or nullptr.
  const SceneObject* Find(const std::string& id) const;
};

/// d_max derived from an object's size: half its bounding-box diagonal plus kDefaultHullMarginM.
double DefaultHullRadius(const Eigen::Vector3d& size_m);

/// Parses a trajectory CSV; `source` names it in errors (InputError with the line number).
/// Quaternions are normalised; one warning goes to stderr when some were off by more than
/// kQuaternionNormTolerance. Refuses NaN/inf, non-increasing time, norm-0 quaternions, a wrong
/// header, a gripper value outside [0, 1] and trajectories of fewer than two samples.
Trajectory ParseTrajectoryCsv(const std::string& text, const std::string& source);
/// Reads a trajectory CSV file (see ParseTrajectoryCsv).
Trajectory LoadTrajectoryCsv(const std::string& path);
/// Formats a trajectory as CSV with the header above; doubles in shortest round-trip form.
std::string FormatTrajectoryCsv(const Trajectory& trajectory);
/// Writes FormatTrajectoryCsv to a file; throws std::runtime_error when it cannot.
void SaveTrajectoryCsv(const Trajectory& trajectory, const std::string& path);

/// Parses a scene YAML text; `source` names it in errors. A scene without objects is refused.
Scene ParseScene(const std::string& yaml_text, const std::string& source);
/// Loads a scene YAML file.
Scene LoadScene(const std::string& path);
/// Writes a scene in the same schema (hull_radius_m always written).
std::string FormatScene(const Scene& scene);

/// Moves one object: p -> p + d, q -> Rz(dyaw) q. Throws std::invalid_argument for an unknown id.
Scene ShiftObject(Scene scene, const std::string& id, const Eigen::Vector3d& d, double dyaw_rad);
/// Applies the rigid motion p -> Rz(yaw) p + d, q -> Rz(yaw) q to every object and tcp_start.
Scene TransformScene(Scene scene, const Eigen::Vector3d& d, double yaw_rad);

/// Writes `text` to `path`; throws std::runtime_error when it cannot.
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace robosched::learning
