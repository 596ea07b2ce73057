// An example robosched driver plugin: an in-process robot that plays commands on the wall
// clock, `time_scale` times faster than real time. It depends on the interface header only
// (robosched/sim/robot_interface.hpp), as a lab's plugin around its robot SDK would; see
// docs/drivers.md. Config (what follows "plugin:PATH.so?"): `time_scale=X&robot=NAME`, both
// optional (defaults 1 and "sim-robot-plugin").
//
// Threading: none. Every method runs on the coordinator's thread; Poll sleeps at most its
// timeout while waiting for the next sample, gripper step or the end of the command.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <optional>
#include <string>
#include <thread>

#include "robosched/sim/robot_interface.hpp"

namespace {

using robosched::DriverError;
using robosched::FaultKind;
using robosched::RobotCommand;
using robosched::RobotEvent;
using robosched::RobotHello;
using Clock = std::chrono::steady_clock;

class SimRobotDriver final : public robosched::RobotDriver {
 public:
  SimRobotDriver(double time_scale, std::string name)
      : time_scale_(time_scale), name_(std::move(name)) {}

  std::string Describe() const override {
    return "sim robot '" + name_ + "', time scale " + std::to_string(time_scale_);
  }

  RobotHello Connect(std::chrono::milliseconds) override {
    Close();
    connected_ = true;
    RobotHello h;
    h.protocol = robosched::kRobotProtocolVersion;
    h.robot = name_;
    h.last_done = last_done_;
    if (has_active_) {
      h.active = active_.id;
      h.active_progress_ns = progress_;
      h.active_gripper_done = gripper_done_;
    }
    return h;
  }

  void Send(const RobotCommand& c) override {
    if (!connected_) throw DriverError(FaultKind::kDisconnect, "sim robot: not connected");
    Advance(Clock::now());
    if (c.kind == RobotCommand::Kind::kStop) {
      if (has_active_ && active_.id == c.id) {
        moving_ = false;
        events_.push_back(Event(RobotEvent::Kind::kStopped, "stop requested"));
      }
      return;  // Completed or unknown: nothing to stop.
    }
    if (c.samples.empty() || c.id == 0)
      throw DriverError(FaultKind::kProtocol, "sim robot: follow needs an id and samples");
    if (c.id <= last_done_) {  // Exactly once: never replay a completed command.
      RobotEvent e;
      e.kind = RobotEvent::Kind::kDone;
      e.command = c.id;
      e.progress_ns = c.duration_ns;
      e.sample = c.samples.size() - 1;
      e.gripper_done = c.gripper.size();
      events_.push_back(e);
      return;
    }
    if (moving_)
      throw DriverError(FaultKind::kProtocol,
                        "sim robot: busy with command " + std::to_string(active_.id));
    // Plays as given; with the id of a stopped command it is that command's remainder.
    active_ = c;
    has_active_ = true;
    progress_ = 0;
    sample_ = 0;
    gripper_done_ = 0;
    moving_ = true;
    wall_start_ = Clock::now();
    progress_start_ = progress_;
    events_.push_back(Event(RobotEvent::Kind::kStarted, ""));
  }

  std::optional<RobotEvent> Poll(std::chrono::milliseconds timeout) override {
    if (!connected_) throw DriverError(FaultKind::kDisconnect, "sim robot: not connected");
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      const auto now = Clock::now();
      Advance(now);
      if (!events_.empty()) {
        RobotEvent e = events_.front();
        events_.pop_front();
        return e;
      }
      if (now >= deadline) return std::nullopt;
      auto wake = deadline;
      if (moving_) wake = std::min(wake, WallAt(NextPoint()));
      std::this_thread::sleep_until(std::max(wake, now + std::chrono::microseconds(50)));
    }
  }

  void Close() noexcept override {
    // Losing the connection stops the arm where it is (a stopped active command).
    Advance(Clock::now());
    moving_ = false;
    events_.clear();
    connected_ = false;
  }

 private:
  RobotEvent Event(RobotEvent::Kind kind, const std::string& reason) const {
    RobotEvent e;
    e.kind = kind;
    e.command = active_.id;
    e.progress_ns = progress_;
    e.sample = sample_;
    e.gripper_done = gripper_done_;
    e.reason = reason;
    return e;
  }
  std::int64_t NextPoint() const {
    std::int64_t next = active_.duration_ns;
    if (sample_ + 1 < active_.samples.size())
      next = std::min(next, active_.samples[sample_ + 1].t_ns);
    if (gripper_done_ < active_.gripper.size())
      next = std::min(next, active_.gripper[gripper_done_].t_ns);
    return next;
  }
  Clock::time_point WallAt(std::int64_t progress) const {
    const double ns = std::ceil(static_cast<double>(progress - progress_start_) / time_scale_);
    return wall_start_ + std::chrono::nanoseconds(static_cast<std::int64_t>(ns) + 1);
  }
  void Advance(Clock::time_point now) {
    if (!moving_) return;
    const double elapsed = static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(now - wall_start_).count());
    const std::int64_t p =
        std::min(active_.duration_ns,
                 progress_start_ + static_cast<std::int64_t>(std::floor(elapsed * time_scale_)));
    progress_ = std::max(progress_, p);
    std::size_t k = sample_;
    while (k + 1 < active_.samples.size() && active_.samples[k + 1].t_ns <= progress_) ++k;
    if (k != sample_) {
      sample_ = k;
      events_.push_back(Event(RobotEvent::Kind::kProgress, ""));
    }
    while (gripper_done_ < active_.gripper.size() &&
           active_.gripper[gripper_done_].t_ns <= progress_)
      ++gripper_done_;
    if (progress_ >= active_.duration_ns) {
      sample_ = active_.samples.size() - 1;
      events_.push_back(Event(RobotEvent::Kind::kDone, ""));
      last_done_ = std::max(last_done_, active_.id);
      moving_ = false;
      has_active_ = false;
    }
  }

  double time_scale_;
  std::string name_;
  bool connected_ = false;
  std::uint64_t last_done_ = 0;
  RobotCommand active_;
  bool has_active_ = false;
  bool moving_ = false;
  std::int64_t progress_ = 0;
  std::size_t sample_ = 0;
  std::size_t gripper_done_ = 0;
  Clock::time_point wall_start_;
  std::int64_t progress_start_ = 0;
  std::deque<RobotEvent> events_;
};

}  // namespace

extern "C" __attribute__((visibility("default"))) int robosched_driver_abi() {
  return robosched::kDriverAbiVersion;
}

/// Config "time_scale=X&robot=NAME"; returns nullptr (and says why on stderr) for a bad one.
extern "C" __attribute__((visibility("default"))) robosched::RobotDriver* robosched_create_driver(
    const char* config) {
  double time_scale = 1.0;
  std::string name = "sim-robot-plugin";
  const std::string text = config != nullptr ? config : "";
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto amp = text.find('&', pos);
    if (amp == std::string::npos) amp = text.size();
    const std::string item = text.substr(pos, amp - pos);
    pos = amp + 1;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "time_scale") {
      char* end = nullptr;
      time_scale = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(time_scale) || time_scale <= 0.0) {
        std::fprintf(stderr, "sim_robot_plugin: time_scale must be a number > 0, got '%s'\n",
                     value.c_str());
        return nullptr;
      }
    } else if (key == "robot") {
      name = value;
    } else {
      std::fprintf(stderr, "sim_robot_plugin: unknown option '%s' (accepted: time_scale, robot)\n",
                   key.c_str());
      return nullptr;
    }
  }
  return new SimRobotDriver(time_scale, name);
}
