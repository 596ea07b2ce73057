// Driver plugins through OpenDriver: the example sim robot plugin plays a command; missing
// files, missing symbols, ABI mismatches and null drivers are refused with clear errors.
#include <gtest/gtest.h>

#include "drivers/driver_test_support.hpp"
#include "robosched/drivers/open_driver.hpp"

namespace robosched::drivers {
namespace {

using namespace std::chrono_literals;
using K = RobotEvent::Kind;

/// OpenDriver(spec) throws E whose message holds `part`.
template <class E>
void ExpectOpenFails(const std::string& spec, const std::string& part) {
  try {
    OpenDriver(spec);
    ADD_FAILURE() << "opened " << spec;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(DriversPlugin, SimRobotPluginPlaysACommand) {
  auto d = OpenDriver(std::string("plugin:") + SIM_ROBOT_PLUGIN + "?time_scale=100&robot=labbot");
  EXPECT_NE(d->Describe().find(SIM_ROBOT_PLUGIN), std::string::npos);
  EXPECT_NE(d->Describe().find("labbot"), std::string::npos);
  const RobotHello h = d->Connect(1000ms);
  EXPECT_EQ(h.robot, "labbot");
  EXPECT_EQ(h.protocol, kRobotProtocolVersion);
  // 2 s at 100x: 20 ms.
  const RobotCommand c = testing::Follow(1, 2.0, 5, {{500'000'000, 1, true, "cup"}});
  const auto t0 = std::chrono::steady_clock::now();
  d->Send(c);
  std::vector<RobotEvent> seen;
  const auto done = testing::PollUntil(*d, K::kDone, &seen);
  ASSERT_TRUE(done.has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 19ms);
  EXPECT_EQ(done->progress_ns, 2'000'000'000);
  EXPECT_EQ(done->gripper_done, 1u);
  EXPECT_EQ(seen.front().kind, K::kStarted);
  EXPECT_GE(seen.size(), 3u);
  // Exactly once across a reconnect: the hello knows command 1 is done; resending it is a no-op.
  d->Close();
  EXPECT_EQ(d->Connect(1000ms).last_done, 1u);
  d->Send(c);
  const auto again = d->Poll(100ms);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->kind, K::kDone);
  // Stop while moving.
  d->Send(testing::Follow(2, 100.0));
  ASSERT_TRUE(testing::PollUntil(*d, K::kStarted).has_value());
  std::this_thread::sleep_for(20ms);
  d->Send(testing::Stop(2));
  const auto stopped = testing::PollUntil(*d, K::kStopped);
  ASSERT_TRUE(stopped.has_value());
  EXPECT_GT(stopped->progress_ns, 0);
  EXPECT_LT(stopped->progress_ns, 100'000'000'000);
}

TEST(DriversPlugin, MissingFileIsRefused) {
  ExpectOpenFails<std::runtime_error>("plugin:/nonexistent/libnothing.so",
                                      "cannot load driver plugin '/nonexistent/libnothing.so'");
  ExpectOpenFails<std::invalid_argument>("plugin:", "no library path");
}

TEST(DriversPlugin, LibraryWithoutTheSymbolsIsRefused) {
  ExpectOpenFails<std::runtime_error>(std::string("plugin:") + NO_SYMBOLS_PLUGIN,
                                      "does not export robosched_driver_abi");
}

TEST(DriversPlugin, AbiMismatchIsRefused) {
  ExpectOpenFails<std::runtime_error>(std::string("plugin:") + ABI_MISMATCH_PLUGIN,
                                      "built for driver ABI 99, this robosched loads ABI 1");
}

TEST(DriversPlugin, NullDriverIsRefused) {
  ExpectOpenFails<std::runtime_error>(std::string("plugin:") + NULL_DRIVER_PLUGIN + "?x=1",
                                      "returned no driver for config 'x=1'");
  // The example plugin refuses a bad config the same way.
  ExpectOpenFails<std::runtime_error>(std::string("plugin:") + SIM_ROBOT_PLUGIN + "?time_scale=0",
                                      "returned no driver");
}

}  // namespace
}  // namespace robosched::drivers
