#pragma once
/// @file scenario.hpp
/// A workcell scenario: robot, deploy areas, objects (with arrival times), behaviors and the
/// scheduler settings. The file schema is documented in docs/scenario-format.md.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "robosched/behaviors/behavior.hpp"
#include "robosched/sim/motion_model.hpp"

namespace robosched {

/// A deploy area: a row of slots along its local x axis where held objects are set down.
struct DeployArea {
  std::string id;
  Pose pose;  ///< Pose of slot 0 (object pose when deposited there).
  int slots = 1;
  double pitch_m = 0.1;  ///< Distance between neighbouring slots along local x.
  int stack = 1;         ///< Objects one slot may hold on top of each other.
  /// Height of the surface the slots lie on (metres). When set, an object deposited in an
  /// empty slot rests with its lowest point there, whatever its height; unset, it goes to the
  /// slot pose (with a placement model: onto the table top when there is a table).
  std::optional<double> surface_z_m;
  /// World pose of an object deposited in slot i.
  Pose SlotPose(int i) const;
};

/// How an object behaves when it is released (docs/physics.md). Defaults: a 100 g part with
/// rubber-like friction that does not bounce.
struct PhysicalProperties {
  enum class ShapeKind { kAuto, kBox, kCylinder, kSphere };
  ShapeKind shape = ShapeKind::kAuto;  ///< kAuto: cylinder when the type says so, else box.
  double mass_kg = 0.1;
  double friction = 0.7;
  double restitution = 0.0;
};

/// An object with the time an observer reports it.
struct ScenarioObject {
  Resource resource;
  double arrival_s = 0.0;
  PhysicalProperties physics;
};

/// A behavior with its scheduling parameters.
struct ScenarioBehavior {
  std::shared_ptr<const Behavior> behavior;
  int priority = 0;         ///< Lower number = higher priority.
  int instance_limit = -1;  ///< -1 = unlimited.
  std::string source;       ///< File it came from (for messages).
};

/// A box of the workcell (table, fixed obstacle): full extents in metres, centre pose.
struct WorkcellBox {
  std::string id;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  Pose pose;
};

/// A box or cylinder of a tool that is not in the URDF (robot.tool_geometry), collision-checked
/// as part of the robot.
struct ToolShape {
  enum class Kind { kBox, kCylinder };
  Kind kind = Kind::kBox;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< kBox: full extents, metres.
  double radius_m = 0.0, length_m = 0.0;             ///< kCylinder, axis along its local z.
  Pose pose;                                         ///< Centre pose in the TCP link's frame.
};

/// The robot and the fixed geometry that planning-aware validation checks motions against.
/// The event engine does not use it.
struct Workcell {
  std::string robot_urdf;           ///< Resolved path; empty: the project's default robot.
  Pose robot_base;                  ///< The robot's root frame in the world.
  std::vector<double> home_joints;  ///< Joint values (rad) near the home pose; empty: default.
  std::string robot_srdf;           ///< Resolved path of the SRDF; empty: none.
  std::string home_state;           ///< robot.home_joints as the name of an SRDF group_state.
  /// Link pairs never checked for collision (robot.allowed_collisions), as written.
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
  std::string tcp_link;  ///< robot.tcp.link; empty: the robot's own tool link.
  Pose tcp_offset;       ///< robot.tcp.offset: the TCP in the frame of tcp_link.
  std::vector<ToolShape> tool_geometry;
  std::optional<WorkcellBox> table =
      WorkcellBox{"table", Eigen::Vector3d(1.2, 1.4, 0.04),
                  Pose{Eigen::Vector3d(0.45, 0.0, -0.02), Eigen::Quaterniond::Identity()}};
  std::vector<WorkcellBox> obstacles;
};

/// Where a newly created process queues when its arrival coincides with an RR slice expiry.
enum class RrArrivalOrder { kBeforePreempted, kAfterPreempted };

/// Where the active process may be preempted (by a slice expiry or a better ready process):
/// at once, at the end of its current segment (the running action), or once its gripper is
/// empty.
enum class PreemptAt { kInstant, kSegmentEnd, kGripperEmpty };

/// Where round robin queues a newly created process: behind every waiting process, or ahead.
enum class RrNewProcess { kTail, kHead };

/// Where a process's first action is generalized from: the arm's home pose (every job as if it
/// started from home; a connect move first goes back there), or the TCP pose where the arm is
/// when the process's first transition begins (the job goes straight on from there).
enum class ConnectFrom { kHome, kCurrent };

/// Which deploy slot a context switch sets a held object down in: the first free slot in area
/// and slot order, or the free slot of any area with the least path cost from the TCP
/// (docs/scenario-format.md, "Where a deposit goes").
enum class DeployPolicy { kFixedRow, kNearestFree };

/// Everything the simulator needs to run one episode. Copyable value.
struct Scenario {
  std::string name;
  std::string source;  ///< File path (for messages).
  Pose home;           ///< TCP home pose; the arm resource's pose.
  RobotLimits limits;
  Workcell workcell;
  std::vector<DeployArea> deploy_areas;
  std::vector<ScenarioObject> objects;
  std::vector<ScenarioBehavior> behaviors;
  std::string scheduler = "fcfs";
  double quantum_s = 0.0;
  RrArrivalOrder rr_arrival_order = RrArrivalOrder::kBeforePreempted;
  PreemptAt preempt_at = PreemptAt::kInstant;
  RrNewProcess rr_new_process = RrNewProcess::kTail;
  ConnectFrom connect_from = ConnectFrom::kHome;
  DeployPolicy deploy = DeployPolicy::kFixedRow;
  double max_time_s = 1e7;  ///< Simulated-time limit; reaching it ends the run with a report.
};

/// The option names of scenario files (`instant`, `segment_end`, `gripper_empty`; `tail`,
/// `head`) and back; nullopt for an unknown name.
std::optional<PreemptAt> PreemptAtNamed(std::string_view name);
std::optional<RrNewProcess> RrNewProcessNamed(std::string_view name);
const char* ToString(PreemptAt v);
const char* ToString(RrNewProcess v);
/// `home`, `current`; nullopt for an unknown name.
std::optional<ConnectFrom> ConnectFromNamed(std::string_view name);
const char* ToString(ConnectFrom v);

/// `fixed_row`, `nearest_free` and back; nullopt for an unknown name.
std::optional<DeployPolicy> DeployPolicyNamed(std::string_view name);
const char* ToString(DeployPolicy v);
/// What an error about an unknown name says before the name given.
inline constexpr const char* kPreemptAtExpected =
    "expected instant, segment_end or gripper_empty, got ";
inline constexpr const char* kRrNewProcessExpected = "expected tail or head, got ";
inline constexpr const char* kConnectFromExpected = "expected home or current, got ";
inline constexpr const char* kDeployPolicyExpected = "expected fixed_row or nearest_free, got ";

/// Loads a scenario file; behavior files are resolved relative to it. Throws InputError.
Scenario LoadScenario(const std::string& path);
/// Parses scenario text; `source` names it in errors and relative paths resolve from `base_dir`.
Scenario ParseScenario(const std::string& text, const std::string& source,
                       const std::string& base_dir);

}  // namespace robosched
