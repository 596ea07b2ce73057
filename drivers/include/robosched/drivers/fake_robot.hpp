#pragma once
/// @file fake_robot.hpp
/// A fake robot that speaks the line protocol (docs/protocol.md) on a TCP port: it plays
/// `follow` trajectories back on the wall clock divided by a time scale, honours `stop`, keeps
/// its state across connections (so a restarted coordinator neither repeats nor skips a
/// command) and injects faults at given robot times. The server runs on its own thread; Start
/// binds and returns, port() tells where it listens.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robosched/sim/robot_interface.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::drivers {

/// A fault the fake robot injects once, when its robot time (the sum of trajectory time played,
/// in command time-line nanoseconds, i.e. scaled time) reaches `at_ns`.
struct FaultSpec {
  /// kDisconnect, kTimeout, kMotion, kGrasp or kEStop.
  FaultKind kind = FaultKind::kMotion;
  std::int64_t at_ns = 0;
};

/// Parses "KIND@SECONDS" (e.g. "motion@2.5"; KIND is disconnect, timeout, motion, grasp or
/// estop). Throws std::invalid_argument with the accepted forms.
FaultSpec ParseFault(const std::string& text);
/// `count` faults of random kinds at random robot times in [0, horizon_ns), sorted by time;
/// robosched::Random (std::mt19937_64) seeded with `seed`: kind BelowByModulo(5), then time
/// Uniform01() * horizon_ns, so every platform draws the same.
std::vector<FaultSpec> RandomFaults(std::uint64_t seed, int count, std::int64_t horizon_ns);

// ---- the fake robot's own timing --------------------------------------------------------------

/// One piece of a follow command, as a robot that takes its own time plays it: a gripper step
/// (close or open) or the move between two consecutive samples. A command is played piece by
/// piece in this order: at each sample first the gripper steps done after it, then the move to
/// the next sample; a last `kHold` piece holds still until `duration_ns`.
struct CommandPiece {
  enum class Type { kMove, kClose, kOpen, kHold };
  Type type = Type::kMove;
  /// kTask, kConnect, kDeploy, kRegrasp or kRestore (see CommandPieces).
  MotionKind kind = MotionKind::kTask;
  double distance_m = 0.0;    ///< kMove: |dp| between the two samples' TCP positions.
  double angle_rad = 0.0;     ///< kMove: rotation angle between their orientations.
  std::int64_t begin_ns = 0;  ///< Where the piece starts on the command's time line.
  std::int64_t end_ns = 0;    ///< Where it ends (>= begin_ns).
  std::size_t sample = 0;     ///< kMove: the sample it leaves; a gripper step: its index.
  std::int64_t commanded_ns() const { return end_ns - begin_ns; }
};

/// The pieces of a follow command, in order, covering [0, duration_ns]. The motion kind comes
/// from the label the coordinator gives (docs/protocol.md): "task ..." is a task trajectory,
/// "connect P" and "switch A -> B" are free moves; in those, a move followed by an open step
/// is a deploy, one followed by a close step a regrasp, the last moves (no step after them) a
/// connect ("connect") or a restore ("switch"). Any other label is played as a task.
std::vector<CommandPiece> CommandPieces(const RobotCommand& command);

/// How a robot times the pieces of one motion kind. SI units; a speed or acceleration of 0
/// means unlimited.
struct KindTiming {
  double linear_speed_m_per_s = 0.1;
  double angular_speed_rad_per_s = 1.0;
  double linear_accel_m_per_s2 = 0.0;
  double angular_accel_rad_per_s2 = 0.0;
  double grasp_s = 0.0;    ///< A close step.
  double release_s = 0.0;  ///< An open step.
};

/// Seconds one move of `distance_m` and `angle_rad` takes at `t`: the slower of the linear and
/// the angular motion, each a rest-to-rest trapezoid (d/v + v/a when d >= v^2/a, else
/// 2 sqrt(d/a); d/v with no acceleration limit). A task move never takes less than
/// `floor_s` (the commanded time: a task trajectory keeps its demonstration's pace). With
/// `d_linear`/`d_angular`, also the derivative of the result by the linear/angular speed.
double MoveSeconds(double distance_m, double angle_rad, double floor_s, const KindTiming& t,
                   double* d_linear = nullptr, double* d_angular = nullptr);

/// The fake robot's hidden time model: per motion kind its own speeds and gripper times, plus
/// noise. Disabled (the default), the robot plays every command exactly on its time line.
struct FakeTimeModel {
  bool enabled = false;
  /// Indexed by MotionKind (kTransfer is unused: a fake robot cannot tell it from a task).
  std::array<KindTiming, 6> kinds{};
  /// Relative noise: every piece's duration is multiplied by max(0, 1 + noise * z), z standard
  /// normal (robosched::Random::Normal, one draw per piece that takes time, in play order).
  double noise = 0.0;
  std::uint64_t seed = 1;  ///< Of the noise (std::mt19937_64).
  KindTiming& of(MotionKind k) { return kinds[static_cast<std::size_t>(k)]; }
  const KindTiming& of(MotionKind k) const { return kinds[static_cast<std::size_t>(k)]; }
};

/// Applies one "KIND.KEY=VALUE" setting (KIND task, connect, deploy, regrasp, restore or all;
/// KEY linear_speed_m_per_s, angular_speed_rad_per_s, linear_accel_m_per_s2,
/// angular_accel_rad_per_s2, grasp_s, release_s; VALUE a finite number >= 0) and enables the
/// model. Throws std::invalid_argument naming the accepted forms.
void ApplyTimeSetting(FakeTimeModel& model, const std::string& setting);

/// Seconds the robot of `model` takes for `piece` without noise (a kHold piece: its commanded
/// time; a disabled model: the commanded time of every piece).
double PieceSeconds(const CommandPiece& piece, const FakeTimeModel& model);

struct FakeRobotOptions {
  std::string host = "127.0.0.1";  ///< Numeric address to listen on.
  std::uint16_t port = 0;          ///< 0: any free port (see FakeRobot::port()).
  double time_scale = 1.0;         ///< 50: plays trajectories fifty times faster than real time.
  std::vector<FaultSpec> faults;   ///< Each fires once.
  std::string log_path;            ///< Appends one JSON line per motion piece/gripper step/fault.
  int max_connections = 0;         ///< Accept this many connections, then finish (0: no limit).
  std::string robot_name = "fake-robot";
  /// Its own timing; disabled: plays each command's time line as given.
  FakeTimeModel time_model;
};

class FakeRobot {
 public:
  explicit FakeRobot(FakeRobotOptions options);
  ~FakeRobot();  ///< Stop().
  FakeRobot(const FakeRobot&) = delete;
  FakeRobot& operator=(const FakeRobot&) = delete;

  /// Binds, listens and starts the server thread. Throws std::runtime_error when it cannot bind.
  void Start();
  /// Closes every connection and joins the server thread (idempotent).
  void Stop();
  /// The port it listens on (after Start).
  std::uint16_t port() const;
  /// "tcp://HOST:PORT" for OpenDriver.
  std::string spec() const;
  /// max_connections were accepted and the last one closed.
  bool finished() const;
  /// Waits until finished() or the timeout; returns finished().
  bool WaitFinished(std::chrono::milliseconds timeout) const;
  /// What a hello would report now (thread-safe).
  RobotHello State() const;
  /// Connections accepted so far.
  int connections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robosched::drivers
