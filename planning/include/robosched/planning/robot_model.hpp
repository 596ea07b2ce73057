#pragma once
/// @file robot_model.hpp
/// A robot manipulator loaded from URDF: kinematic tree, joint limits, collision geometry and
/// the tool. Forward kinematics and the TCP Jacobian use Eigen. Units: metres, radians,
/// seconds; all poses are in the URDF's root frame unless stated.
///
/// The model is an immutable value once loaded (thread-safe to share); joint values are
/// passed in, never stored (state apart from code, as in Drake's Context).

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace robosched::planning {

/// A robot description that cannot be used: file, element and what was expected.
struct RobotModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A triangle mesh in its own frame, metres, with the URDF's scale already applied.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::string source;  ///< File it came from (for messages).
};

/// One collision shape, placed in its link's frame.
struct Geometry {
  enum class Kind { kBox, kCylinder, kSphere, kMesh };
  Kind kind = Kind::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  ///< Full extents (kBox).
  double radius = 0.0;                       ///< kCylinder (axis along local z) and kSphere.
  double length = 0.0;                       ///< kCylinder.
  std::shared_ptr<const TriangleMesh> mesh;  ///< kMesh.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< Shape pose in the link frame.
};

enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed };

struct Link {
  std::string name;
  int parent_joint = -1;  ///< Index into RobotModel::joints(); -1 for the root.
  std::vector<Geometry> collision;
};

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< Child frame at q = 0.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< Unit axis in the joint frame.
  double lower = 0.0, upper = 0.0;  ///< rad or m (continuous joints: -pi..pi unless given).
  double velocity = 0.0;            ///< rad/s or m/s.
  int dof_index = -1;               ///< Position in the joint vector q; -1 for fixed joints.
};

/// The tool mounted on the flange: where the TCP is and what collides.
struct Tool {
  std::string attach_link;  ///< Empty: the tip of the longest movable chain.
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();  ///< TCP in the attach link's frame.
  std::vector<Geometry> collision;  ///< Gripper shapes in the attach link's frame.
};

/// Scratch of forward kinematics, owned by the caller (Pinocchio's model/data split): the
/// model stays const and shareable between threads, each thread keeps its own workspace.
struct KinematicsWorkspace {
  std::vector<Eigen::Isometry3d> link_poses;  ///< Per link, in the frame the root was put in.
};

/// Copyable and cheap to copy: copies share the immutable loaded data.
class RobotModel {
 public:
  /// Loads a URDF file; mesh paths (relative or package://) resolve against its folder.
  static RobotModel LoadUrdf(const std::string& path, Tool tool = {});
  /// Parses URDF text; `source` names it in errors, meshes resolve against `base_dir`.
  static RobotModel ParseUrdf(const std::string& xml, const std::string& source,
                              const std::string& base_dir, Tool tool = {});

  const std::string& name() const;
  int dof() const;                                 ///< Number of movable joints.
  const std::vector<Link>& links() const;          ///< Root first, parents before children.
  const std::vector<Joint>& joints() const;        ///< Parents before children.
  const std::vector<int>& movable_joints() const;  ///< joints() indices in q order (from root).
  int LinkIndex(const std::string& name) const;    ///< -1 when unknown.
  int tool_link() const;                           ///< Link the tool is attached to.
  const Tool& tool() const;
  Eigen::VectorXd lower_limits() const;
  Eigen::VectorXd upper_limits() const;
  Eigen::VectorXd velocity_limits() const;
  std::vector<std::string> warnings() const;  ///< E.g. missing visual meshes, ignored.
  const std::string& source() const;          ///< The URDF file (or source name) it came from.

  /// Poses of every link in the root frame at joint values q (size dof()).
  void ForwardKinematics(const Eigen::VectorXd& q,
                         std::vector<Eigen::Isometry3d>* link_poses) const;
  /// Poses of every link at q with the root frame placed at `root_pose` (e.g. the robot's
  /// base in the world), into `workspace` (no allocation after the first call).
  void ForwardKinematics(const Eigen::VectorXd& q, const Eigen::Isometry3d& root_pose,
                         KinematicsWorkspace* workspace) const;
  Eigen::Isometry3d LinkPose(const Eigen::VectorXd& q, int link) const;
  Eigen::Isometry3d TcpPose(const Eigen::VectorXd& q) const;
  /// 6 x dof geometric Jacobian of the TCP in the root frame: rows 0-2 linear, 3-5 angular.
  Eigen::Matrix<double, 6, Eigen::Dynamic> TcpJacobian(const Eigen::VectorXd& q) const;
  /// The same Jacobian and the TCP pose in one pass, into caller-owned storage (no allocation
  /// once `jacobian` has dof() columns).
  void TcpJacobian(const Eigen::VectorXd& q, Eigen::Isometry3d* tcp,
                   Eigen::Matrix<double, 6, Eigen::Dynamic>* jacobian) const;
  bool WithinLimits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;
  /// Link pairs joined by a joint (directly or through fixed joints): the default
  /// allowed-collision pairs for self-collision checks, each (lower index, higher index).
  std::vector<std::pair<int, int>> AdjacentLinkPairs() const;

 private:
  struct Data;
  void CheckSize(const Eigen::VectorXd& q) const;  ///< Throws std::invalid_argument.
  void ForwardKinematicsFrom(const Eigen::VectorXd& q, const Eigen::Isometry3d& root_pose,
                             std::vector<Eigen::Isometry3d>* link_poses) const;
  std::shared_ptr<const Data> data_;
};

/// Damped-least-squares inverse kinematics.
struct IkOptions {
  int max_iterations = 300;
  double position_tolerance_m = 1e-5;
  double orientation_tolerance_rad = 1e-4;
  double damping = 0.02;
  double posture_gain = 0.1;  ///< Null-space pull to `posture` for redundant arms.
  Eigen::VectorXd posture;    ///< Empty: middle of the joint ranges.
  double max_step_rad = 0.4;  ///< Largest joint change per iteration (rad or m).
  /// Further deterministic starts when the seed fails (mid-range posture, then seeded random
  /// configurations). SolvePathIk uses them for the first sample only, to stay continuous.
  int restarts = 4;
};

struct IkResult {
  bool ok = false;
  Eigen::VectorXd q;
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;
  int iterations = 0;
  std::string message;  ///< Why it failed (out of reach, joint limits), empty when ok.
};

/// Joint values that put the TCP at `target` (root frame), starting from `seed`.
IkResult SolveIk(const RobotModel& robot, const Eigen::Isometry3d& target,
                 const Eigen::VectorXd& seed, const IkOptions& options = {});

struct PathIkResult {
  bool ok = false;
  std::vector<Eigen::VectorXd> q;  ///< One per path sample solved so far.
  int failed_index = -1;           ///< First sample that could not be reached.
  std::string message;
};

/// IK for every sample of a TCP path, each seeded from the previous solution so the joint
/// trajectory stays continuous; stops at the first unreachable sample.
PathIkResult SolvePathIk(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& path,
                         const Eigen::VectorXd& seed, const IkOptions& options = {});

}  // namespace robosched::planning
