#include "robosched/sim/engine/event_loop.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace robosched::engine {
namespace {

/// Records the phases it is called in, as "t:phase".
class Recorder final : public InstantHandler {
 public:
  explicit Recorder(EventLoop& loop) : loop_(loop) {}
  void OnArrival(std::size_t object) override { Log("arrival" + std::to_string(object)); }
  void OnRobotEvent(const RobotEvent& e) override {
    Log(e.kind == RobotEvent::Kind::kDone ? "robot_done" : "robot");
  }
  void OnSliceExpiry(std::uint64_t generation) override {
    Log("expiry" + std::to_string(generation));
  }
  bool Decide() override {
    Log("decide");
    return --decisions_left != 0;
  }
  std::vector<std::string> log;
  int decisions_left = -1;

 private:
  void Log(const std::string& what) { log.push_back(FormatSeconds(loop_.now()) + ":" + what); }
  EventLoop& loop_;
};

SimTime S(double s) { return SimTime::Seconds(s); }

TEST(EventLoop, PhasesInsideOneInstantAndTimeOrder) {
  SimulatedRobot robot;
  EventLoop loop(robot, S(100));
  Recorder r(loop);
  loop.Schedule(S(5), Timer{Timer::Kind::kSliceExpiry, 0, 7});
  loop.Schedule(S(5), Timer{Timer::Kind::kArrival, 1, 0});
  loop.Schedule(S(3), Timer{Timer::Kind::kArrival, 0, 0});
  RobotCommand cmd;
  cmd.id = 1;
  cmd.duration_ns = S(5).ns();
  robot.Begin(cmd, SimTime::Zero());  // done at 5 s: between the arrival and the expiry
  EXPECT_EQ(loop.Run(r), LoopEnd::kDrained);
  EXPECT_EQ(r.log, (std::vector<std::string>{"3.000000000:arrival0", "3.000000000:decide",
                                             "5.000000000:arrival1", "5.000000000:robot_done",
                                             "5.000000000:expiry7", "5.000000000:decide"}));
  EXPECT_EQ(loop.events(), 4u);
  EXPECT_EQ(loop.now(), S(5));
}

TEST(EventLoop, ScheduledArrivalsComeInTimeThenObjectOrderBeforeQueuedTimers) {
  SimulatedRobot robot;
  EventLoop loop(robot, S(100));
  Recorder r(loop);
  // Objects 0..3 out of time order, two at 5 s; a queued arrival and an expiry at 5 s too.
  loop.ScheduleArrivals({S(5), S(2), S(5), S(8)});
  loop.Schedule(S(5), Timer{Timer::Kind::kSliceExpiry, 0, 3});
  loop.Schedule(S(5), Timer{Timer::Kind::kArrival, 9, 0});
  loop.Schedule(S(6), Timer{Timer::Kind::kWake, 0, 0});
  EXPECT_EQ(loop.Run(r), LoopEnd::kDrained);
  EXPECT_EQ(r.log, (std::vector<std::string>{"2.000000000:arrival1", "2.000000000:decide",
                                             "5.000000000:arrival0", "5.000000000:arrival2",
                                             "5.000000000:arrival9", "5.000000000:expiry3",
                                             "5.000000000:decide", "6.000000000:decide",
                                             "8.000000000:arrival3", "8.000000000:decide"}));
  EXPECT_EQ(loop.events(), 6u);  // a wake only ends its instant with a decision

  // The time limit counts the scheduled arrivals as timers.
  EventLoop limited(robot, S(10));
  Recorder l(limited);
  limited.ScheduleArrivals({S(2), S(20)});
  EXPECT_EQ(limited.Run(l), LoopEnd::kTimeLimit);
  EXPECT_EQ(l.log, (std::vector<std::string>{"2.000000000:arrival0", "2.000000000:decide"}));
  EXPECT_EQ(limited.now(), S(2));
}

TEST(EventLoop, StopsAtTheTimeLimitAndOnRequest) {
  SimulatedRobot robot;
  EventLoop loop(robot, S(10));
  Recorder r(loop);
  loop.Schedule(S(2), Timer{Timer::Kind::kArrival, 0, 0});
  loop.Schedule(S(20), Timer{Timer::Kind::kArrival, 1, 0});
  EXPECT_EQ(loop.Run(r), LoopEnd::kTimeLimit);
  EXPECT_EQ(loop.now(), S(2));  // the clock never passes the limit

  EventLoop stopping(robot, S(10));
  Recorder s(stopping);
  s.decisions_left = 1;
  stopping.Schedule(S(1), Timer{Timer::Kind::kArrival, 0, 0});
  stopping.Schedule(S(2), Timer{Timer::Kind::kArrival, 1, 0});
  EXPECT_EQ(stopping.Run(s), LoopEnd::kStopped);
  EXPECT_EQ(s.log.size(), 2u);
}

TEST(EventLoop, AdvanceToNeverGoesBack) {
  SimulatedRobot robot;
  EventLoop loop(robot, S(10));
  loop.AdvanceTo(S(4));
  loop.AdvanceTo(S(3));
  EXPECT_EQ(loop.now(), S(4));
}

}  // namespace
}  // namespace robosched::engine
