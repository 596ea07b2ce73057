#pragma once
/// @file robot_interface.hpp
/// The one event interface between the coordinator (processes, scheduler, world model) and
/// whatever moves the arm. The coordinator sends commands (follow this trajectory, stop at the
/// next safe point) and receives events (started, progress, done, stopped, failed). Perception
/// is the same kind of seam: observers report objects that appear, move or vanish.
///
/// The discrete-event simulator implements the robot side on simulated time; a RobotDriver
/// implements it on a real (or fake) robot, on the wall clock, with asynchronous events. Drivers
/// are loaded as plugins (see RoboschedCreateDriverFn) or speak the line protocol of
/// docs/protocol.md over TCP.
///
/// Units: metres, seconds, radians; times are integer nanoseconds; quaternions w, x, y, z.
/// Poses are TCP poses in the world (robot base) frame.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "robosched/behaviors/pose.hpp"

namespace robosched {

/// One waypoint of a commanded TCP trajectory.
struct CommandSample {
  std::int64_t t_ns = 0;  ///< When the TCP must reach `pose`, from the command's start.
  Pose pose;              ///< TCP pose, world frame.
};

/// A gripper action inside a trajectory: done when the TCP has reached `after_sample`, it ends
/// (the fingers have closed or opened) at `t_ns`. The trajectory holds still meanwhile: the next
/// sample's time is >= `t_ns`.
struct GripperStep {
  std::int64_t t_ns = 0;
  std::size_t after_sample = 0;  ///< Index into RobotCommand::samples.
  bool close = false;            ///< true: close (grasp), false: open (release).
  std::string object;            ///< Object id grasped or released (may be empty).
};

/// What the coordinator asks of the robot. Copyable value.
struct RobotCommand {
  enum class Kind {
    kFollow,  ///< Follow `samples` (and do `gripper` steps on the way), then report done.
    kStop,    ///< Stop the running command at the next safe point and report stopped.
  };
  Kind kind = Kind::kFollow;
  std::uint64_t id = 0;  ///< Unique within a run, increasing from 1; kStop: the command to stop.
  std::string label;     ///< What it is for ("task pick#1 t0", "switch to place#2"), for logs.
  std::int64_t duration_ns = 0;  ///< kFollow: samples.back().t_ns (>= every gripper step's end).
  std::vector<CommandSample> samples;  ///< kFollow: at least one, times non-decreasing.
  std::vector<GripperStep> gripper;    ///< kFollow: in time order.
};

/// Why a command or the connection failed.
enum class FaultKind {
  kNone,
  kMotion,      ///< The robot could not follow the trajectory (limit, collision, controller).
  kGrasp,       ///< A close step did not end with the object in the gripper.
  kEStop,       ///< Emergency stop pressed; no motion until it is released on the robot.
  kTimeout,     ///< The robot did not answer in time.
  kDisconnect,  ///< The connection to the robot was lost.
  kProtocol,    ///< The peer sent something that breaks the protocol.
};
/// "none", "motion", "grasp", "estop", "timeout", "disconnect", "protocol".
const char* ToString(FaultKind kind);

/// What the robot reports. Copyable value.
struct RobotEvent {
  enum class Kind {
    kStarted,     ///< The command began moving.
    kProgress,    ///< The TCP reached `sample` (sent at most once per sample; optional).
    kDone,        ///< The command completed, every gripper step done.
    kStopped,     ///< Stopped on request (or on disconnect) after `progress_ns`.
    kFailed,      ///< The command failed after `progress_ns`: `fault`, `reason`.
    kObjectSeen,  ///< Perception: `object` appeared or moved to `pose`.
    kObjectGone,  ///< Perception: `object` vanished from view.
  };
  Kind kind = Kind::kDone;
  std::uint64_t command = 0;     ///< The command this is about (0 for perception events).
  std::int64_t progress_ns = 0;  ///< How far into the command's time line the robot got.
  std::size_t sample = 0;        ///< Last sample reached.
  /// kStopped/kFailed: gripper steps of the command that were completed (a prefix).
  std::size_t gripper_done = 0;
  FaultKind fault = FaultKind::kNone;
  std::string reason;  ///< Human-readable, for kFailed/kStopped.
  std::string object;  ///< Perception events.
  Pose pose;           ///< kObjectSeen.
};

/// What the robot says when a connection opens: its protocol and where it stands, so that a
/// restarted coordinator neither repeats nor skips a command.
struct RobotHello {
  int protocol = 0;             ///< Protocol version the robot speaks.
  std::string robot;            ///< Free-form robot name.
  std::uint64_t last_done = 0;  ///< Highest command id that completed (0: none).
  /// A command that was accepted and not completed (stopped or still moving), if any.
  std::optional<std::uint64_t> active;
  std::int64_t active_progress_ns = 0;  ///< How far `active` got.
  std::size_t active_gripper_done = 0;  ///< Gripper steps of `active` completed.
  bool moving = false;                  ///< `active` is still moving.
  bool estopped = false;                ///< The emergency stop is engaged.
};

/// A driver could not do what was asked (connection refused or lost, timeout, protocol error).
struct DriverError : std::runtime_error {
  DriverError(FaultKind kind, const std::string& what) : std::runtime_error(what), fault(kind) {}
  FaultKind fault;
};

/// A robot, as the real-time executor drives it. One coordinator thread calls every method;
/// events may arrive on the driver's own threads but are handed out only by Poll. Every wait
/// is bounded by the timeout given.
class RobotDriver {
 public:
  virtual ~RobotDriver() = default;
  /// Where the driver points ("tcp://127.0.0.1:5050", "plugin:/opt/lab/libkuka.so").
  virtual std::string Describe() const = 0;
  /// Opens (or reopens) the connection and returns the robot's greeting. Throws DriverError.
  virtual RobotHello Connect(std::chrono::milliseconds timeout) = 0;
  /// Sends one command. Throws DriverError (kDisconnect, kProtocol).
  virtual void Send(const RobotCommand& command) = 0;
  /// The next event, waiting at most `timeout`; nullopt when none came in time. Throws
  /// DriverError when the connection is lost or the peer breaks the protocol.
  virtual std::optional<RobotEvent> Poll(std::chrono::milliseconds timeout) = 0;
  /// Closes the connection (idempotent, never throws).
  virtual void Close() noexcept = 0;
};

/// What is left of `command` after `progress_ns` of it, with its first `gripper_done` gripper
/// steps done: the TCP pose reached then (interpolated between samples) as the first sample,
/// the later samples and the remaining steps shifted to start at 0. Used to resume a command
/// after a disconnect or a restart. The id and label are kept.
RobotCommand RemainderOf(const RobotCommand& command, std::int64_t progress_ns,
                         std::size_t gripper_done);

/// The version of the command/event protocol this build speaks (docs/protocol.md).
inline constexpr int kRobotProtocolVersion = 1;

/// Plugin ABI version: a plugin exports `robosched_driver_abi` returning this number.
inline constexpr int kDriverAbiVersion = 1;

/// Shared-library plugins export these two C functions (see docs/drivers.md):
///   extern "C" int robosched_driver_abi();                       // == kDriverAbiVersion
///   extern "C" robosched::RobotDriver* robosched_create_driver(const char* config);
/// The returned driver is owned by the caller and deleted through its virtual destructor;
/// `config` is whatever followed "plugin:PATH.so?" on the command line (may be empty).
using RoboschedDriverAbiFn = int (*)();
using RoboschedCreateDriverFn = RobotDriver* (*)(const char* config);

}  // namespace robosched
