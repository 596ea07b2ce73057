#include "robosched/sim/engine/invariant_checker.hpp"

#include <gtest/gtest.h>

#include "engine_fixture.hpp"

namespace robosched::engine {
namespace {

using testing::EngineFixture;

struct Checked : EngineFixture {
  std::vector<ProcessContext> contexts;
  MetricsRecorder metrics;
  InvariantChecker checker{scenario, *kernel, *world, contexts, metrics, /*physics=*/false};
};

TEST(InvariantChecker, AConsistentWorkcellPasses) {
  Checked c;
  EXPECT_NO_THROW(c.checker.OnInstantEnd(kNoProcess, false));
  c.world->Grasp(c.a, kNoProcess, Pose::Identity());
  EXPECT_NO_THROW(c.checker.OnInstantEnd(kNoProcess, false));
}

TEST(InvariantChecker, AnObjectInTheGripperThatTheRobotDoesNotHold) {
  Checked c;
  c.world->SetPlace(c.b, Place::kGripper);
  EXPECT_THROW(c.checker.OnInstantEnd(kNoProcess, false), InvariantViolation);
}

TEST(InvariantChecker, ADeployedObjectInNoSlot) {
  Checked c;
  c.world->SetPlace(c.a, Place::kDeployed);
  EXPECT_THROW(c.checker.OnInstantEnd(kNoProcess, false), InvariantViolation);
}

TEST(InvariantChecker, ADepositThatNoProcessOwns) {
  Checked c;
  c.world->Grasp(c.a, 0, Pose::Identity());
  c.world->DepositHeld({0, 0});
  c.world->Grasp(c.b, 1, Pose::Identity());
  c.world->DepositHeld({0, 0});
  // The deposits were made for process ids the engine has no context for.
  try {
    c.checker.OnInstantEnd(kNoProcess, false);
    FAIL() << "no violation";
  } catch (const InvariantViolation& e) {
    EXPECT_NE(std::string(e.what()).find("deployed for 0 processes"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace robosched::engine
