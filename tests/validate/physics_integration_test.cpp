// Bullet placement inside the simulator: settled poses feed the world, deploy slots are chosen
// where objects rest, unstable placements are reported and never lose the object.
#include <gtest/gtest.h>

#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/placement.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

const Scenario& Paper() {
  static const Scenario sc =
      LoadScenario((testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string());
  return sc;
}

RunResult RunEpisode(const Scenario& sc, const std::string& scheduler, double quantum,
                     const PlacementModel* placement, bool trace = false) {
  const auto policy = MakePolicy(scheduler, quantum);
  SimOptions o;
  o.placement = placement;
  o.record_motions = true;
  o.record_trace = trace;
  return Simulate(sc, *policy, o);
}

class PaperWithPhysics : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(PaperWithPhysics, EveryPlacementIsStableAndTheScheduleBarelyMoves) {
  const BulletPlacementModel bullet;
  const RunResult plain = RunEpisode(Paper(), GetParam().first, GetParam().second, nullptr);
  const RunResult phys = RunEpisode(Paper(), GetParam().first, GetParam().second, &bullet);
  ASSERT_EQ(phys.outcome, RunOutcome::kCompleted);
  ASSERT_FALSE(phys.placements.empty());
  for (const auto& p : phys.placements) EXPECT_TRUE(p.stable) << p.object << ": " << p.reason;
  EXPECT_EQ(phys.placements.size(), plain.placements.size());
  EXPECT_EQ(phys.context_switches(), plain.context_switches());
  // Settled poses differ from released ones by millimetres; so do the move times.
  EXPECT_NEAR(phys.total.seconds(), plain.total.seconds(), 0.01 * plain.total.seconds());
  EXPECT_NEAR(phys.mean_flow_s(), plain.mean_flow_s(), 0.01 * plain.mean_flow_s());
}

INSTANTIATE_TEST_SUITE_P(Policies, PaperWithPhysics,
                         ::testing::Values(std::make_pair("ps", 0.0), std::make_pair("sjf", 0.0),
                                           std::make_pair("rr", 40.0)),
                         [](const auto& info) {
                           return std::string(info.param.first) +
                                  std::to_string(static_cast<int>(info.param.second));
                         });

TEST(PhysicsInSimulator, SameInputsGiveBitIdenticalSettledPoses) {
  const BulletPlacementModel bullet;
  const RunResult a = RunEpisode(Paper(), "rr", 40.0, &bullet);
  const RunResult b = RunEpisode(Paper(), "rr", 40.0, &bullet);
  ASSERT_EQ(a.placements.size(), b.placements.size());
  for (std::size_t i = 0; i < a.placements.size(); ++i) {
    EXPECT_EQ(a.placements[i].pose.position, b.placements[i].pose.position);
    EXPECT_EQ(a.placements[i].pose.orientation.coeffs(), b.placements[i].pose.orientation.coeffs());
  }
  EXPECT_EQ(a.total, b.total);
}

TEST(PhysicsInSimulator, RegraspGoesToWhereTheDeployedObjectSettled) {
  const BulletPlacementModel bullet;
  const RunResult r = RunEpisode(Paper(), "rr", 40.0, &bullet);
  int checked = 0;
  for (const auto& p : r.placements) {
    if (!p.deploy) continue;
    // The next regrasp of this object: its TCP goal times the grasp offset is the settled pose.
    for (const auto& m : r.motions) {
      if (m.kind != MotionKind::kRegrasp || m.start < p.time || m.tools.empty() ||
          m.tools[0].object != p.object) {
        continue;
      }
      const Pose obj = m.poses.back() * m.tools[0].offset;
      EXPECT_LT(TranslationDistance(obj, p.pose), 1e-9) << p.object;
      EXPECT_LT(RotationDistance(obj, p.pose), 1e-6) << p.object;
      // The settled deploy pose is a few millimetres from the slot, not exactly on it.
      ++checked;
      break;
    }
  }
  EXPECT_GT(checked, 0);
}

TEST(PhysicsInSimulator, ObjectDroppedBesideTheTableIsReportedAndStaysInTheWorld) {
  Scenario sc = Paper();
  // A table that ends before the red bin: the red cubes fall past its edge.
  double bin_y = 0.0;
  for (const auto& o : sc.objects) {
    if (o.resource.id == "bin_red") bin_y = o.resource.pose.position.y();
  }
  sc.objects.erase(
      std::remove_if(sc.objects.begin(), sc.objects.end(),
                     [](const ScenarioObject& o) { return o.resource.id == "bin_red"; }),
      sc.objects.end());
  ScenarioObject ghost;  // a bin resource with no physical extent: the cube is dropped in the air
  for (const auto& o : Paper().objects) {
    if (o.resource.id == "bin_red") ghost = o;
  }
  ghost.resource.size_m = Eigen::Vector3d::Zero();
  sc.objects.push_back(ghost);
  WorkcellBox table = *sc.workcell.table;
  const double far_edge = bin_y > 0 ? bin_y - 0.15 : bin_y + 0.15;
  const double near_edge = bin_y > 0 ? -0.7 : 0.7;
  table.pose.position.y() = (far_edge + near_edge) / 2;
  table.size_m.y() = std::abs(far_edge - near_edge);
  sc.workcell.table = table;
  const BulletPlacementModel bullet;
  const RunResult r = RunEpisode(sc, "ps", 0.0, &bullet, true);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  int unstable = 0;
  for (const auto& p : r.placements) {
    if (p.stable) continue;
    ++unstable;
    EXPECT_EQ(p.object.rfind("cube_red", 0), 0u) << p.object;
    EXPECT_NE(p.reason.find("fell"), std::string::npos) << p.reason;
  }
  EXPECT_EQ(unstable, 2);
  EXPECT_EQ(r.unstable_placements(), 2);
  bool traced = false;
  for (const auto& e : r.trace) traced = traced || e.event == "unstable_placement";
  EXPECT_TRUE(traced);
  // The fallen cube is still accounted for: later motions see it in the world.
  bool seen = false;
  for (const auto& m : r.motions) {
    for (const auto& o : m.world)
      seen = seen || (o.id == "cube_red_1" && m.start > r.placements[0].time);
  }
  EXPECT_TRUE(seen);
}

}  // namespace
}  // namespace robosched
