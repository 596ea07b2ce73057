// Planner-aware validation of whole schedules on the project's KUKA LWR 4.
#include "robosched/sim/validation.hpp"

#include <gtest/gtest.h>

#include "robosched/planning/collision_scene.hpp"
#include "robosched/scheduler/policy.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

const Scenario& Paper() {
  static const Scenario sc =
      LoadScenario((testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string());
  return sc;
}

std::shared_ptr<const planning::RobotModel> Robot() {
  static const auto robot =
      std::make_shared<const planning::RobotModel>(planning::RobotModel::LoadUrdf(
          (testing::SourceDir() / "experiments/robots/kuka_lwr4/kuka_lwr4.urdf").string()));
  return robot;
}

RunResult Schedule(const Scenario& sc, const std::string& scheduler, double quantum) {
  const auto policy = MakePolicy(scheduler, quantum);
  SimOptions o;
  o.record_motions = true;
  return Simulate(sc, *policy, o);
}

const MotionRecord* FirstOf(const RunResult& run, MotionKind kind) {
  for (const auto& m : run.motions) {
    if (m.kind == kind) return &m;
  }
  return nullptr;
}

// The pose of `m` half-way in space: the one nearest the midpoint of its first and last poses.
// (The middle sample is not: the replayed hand tremor puts many samples where the hand was slow,
// near the object at the end of the reach.)
Pose HalfWay(const MotionRecord& m) {
  const Eigen::Vector3d mid = 0.5 * (m.poses.front().position + m.poses.back().position);
  const Pose* best = &m.poses.front();
  for (const auto& p : m.poses) {
    if ((p.position - mid).norm() < (best->position - mid).norm()) best = &p;
  }
  return *best;
}

TEST(Validation, DefaultScenarioPasses) {
  const RunResult run = Schedule(Paper(), "ps", 0.0);
  const ValidationReport r = ValidateSchedule(Paper(), run, Robot());
  ASSERT_EQ(r.motions.size(), run.motions.size());
  for (const auto& m : r.motions) {
    EXPECT_NE(m.status, MotionStatus::kFailed) << m.index << " " << m.reason;
    EXPECT_FALSE(m.trajectory.t.empty());
  }
  EXPECT_TRUE(r.passed());
  EXPECT_EQ(r.ok + r.replanned, static_cast<int>(r.motions.size()));
  EXPECT_EQ(r.joint_names.size(), 7u);
}

TEST(Validation, RoundRobinWithContextSwitchesPasses) {
  const RunResult run = Schedule(Paper(), "rr", 40.0);
  ASSERT_NE(FirstOf(run, MotionKind::kDeploy), nullptr);
  const ValidationReport r = ValidateSchedule(Paper(), run, Robot());
  for (const auto& m : r.motions)
    EXPECT_NE(m.status, MotionStatus::kFailed) << m.index << " " << m.reason;
}

TEST(Validation, ObstacleAcrossATransferIsReplannedAroundAndRechecked) {
  const RunResult run = Schedule(Paper(), "ps", 0.0);
  const MotionRecord* transfer = FirstOf(run, MotionKind::kTransfer);
  ASSERT_NE(transfer, nullptr);
  // A box where the TCP passes half-way through the first transfer (the reach from home to the
  // first object).
  const Pose mid = HalfWay(*transfer);
  ValidationOptions o;
  WorkcellBox box;
  box.id = "obstacle_1";
  box.size_m = Eigen::Vector3d(0.04, 0.04, 0.04);
  box.pose.position = mid.position;
  o.extra_obstacles.push_back(box);
  const ValidationReport r = ValidateSchedule(Paper(), run, Robot(), o);
  EXPECT_TRUE(r.passed());
  const MotionCheck* replanned = nullptr;
  for (const auto& m : r.motions) {
    if (m.status == MotionStatus::kReplanned && !replanned) replanned = &m;
  }
  ASSERT_NE(replanned, nullptr);
  ASSERT_TRUE(replanned->collision.has_value());
  EXPECT_TRUE(replanned->collision->body_b == "obstacle_1" ||
              replanned->collision->body_a == "obstacle_1");
  EXPECT_GT(replanned->planned_duration_s, 0.0);
  // Independent dense re-check of the replanned joint motion against the obstacle alone.
  planning::CollisionScene scene(Robot());
  scene.AddObstacle("obstacle_1", planning::BoxShape(box.size_m, [&] {
                      Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
                      iso.translate(box.pose.position);
                      return iso;
                    }()));
  const auto& traj = replanned->trajectory;
  ASSERT_GE(traj.q.size(), 2u);
  for (std::size_t k = 0; k + 1 < traj.q.size(); ++k) {
    for (int i = 0; i <= 200; ++i) {
      const double s = i / 200.0;
      const Eigen::VectorXd q = traj.q[k] + s * (traj.q[k + 1] - traj.q[k]);
      ASSERT_FALSE(scene.InCollision(q)) << "segment " << k << " at " << s;
    }
  }
}

TEST(Validation, ObstacleEnclosingAnObjectFailsWithTheReason) {
  const RunResult run = Schedule(Paper(), "ps", 0.0);
  ValidationOptions o;
  WorkcellBox cage;
  cage.id = "cage";
  cage.size_m = Eigen::Vector3d(0.16, 0.16, 0.16);
  for (const auto& obj : Paper().objects) {
    if (obj.resource.id == "cube_red_1") cage.pose = obj.resource.pose;
  }
  cage.pose.orientation = Eigen::Quaterniond::Identity();
  o.extra_obstacles.push_back(cage);
  const ValidationReport r = ValidateSchedule(Paper(), run, Robot(), o);
  EXPECT_FALSE(r.passed());
  const MotionCheck* failed = nullptr;
  for (const auto& m : r.motions) {
    if (m.status == MotionStatus::kFailed && !failed) failed = &m;
  }
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(failed->kind, MotionKind::kTask);
  ASSERT_TRUE(failed->collision.has_value());
  EXPECT_EQ(failed->collision->body_b, "cage");
  EXPECT_NE(failed->reason.find("cage"), std::string::npos) << failed->reason;
  const std::string json = ValidationReportJson(r);
  EXPECT_NE(json.find("\"passed\": false"), std::string::npos);
  EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos);
}

TEST(Validation, ObjectOutOfReachIsReported) {
  Scenario sc = Paper();
  for (auto& obj : sc.objects) {
    if (obj.resource.id == "cube_red_1")
      obj.resource.pose.position = Eigen::Vector3d(1.6, 0.2, 0.025);
  }
  const RunResult run = Schedule(sc, "ps", 0.0);
  const ValidationReport r = ValidateSchedule(sc, run, Robot());
  EXPECT_FALSE(r.passed());
  bool unreachable = false, at_cube = false;
  const Eigen::Vector3d shoulder(0.0, 0.0, 0.31);
  for (const auto& m : r.motions) {
    if (!m.unreachable) continue;
    unreachable = true;
    EXPECT_EQ(m.status, MotionStatus::kFailed);
    EXPECT_FALSE(m.unreachable->message.empty());
    // Out of the arm's reach (the wrist, 0.198 m above a downward TCP, is at most 0.79 m from
    // the shoulder): at the moved cube, or where the reach towards it leaves the workspace.
    const Eigen::Vector3d& p = m.unreachable->pose.position;
    EXPECT_GT((p - shoulder).norm(), 0.79) << m.index << " " << m.reason;
    if ((p.head<2>() - Eigen::Vector2d(1.6, 0.2)).norm() < 0.05) at_cube = true;
  }
  EXPECT_TRUE(unreachable);
  EXPECT_TRUE(at_cube);
}

TEST(Validation, ObstacleOnTheRobotIsAnError) {
  const RunResult run = Schedule(Paper(), "ps", 0.0);
  ValidationOptions o;
  WorkcellBox box;
  box.id = "on_robot";
  box.size_m = Eigen::Vector3d(0.2, 0.2, 0.2);
  box.pose.position = Eigen::Vector3d(0.0, 0.0, 0.35);
  o.extra_obstacles.push_back(box);
  try {
    ValidateSchedule(Paper(), run, Robot(), o);
    FAIL() << "expected ValidationError";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("on_robot"), std::string::npos) << e.what();
  }
}

TEST(Validation, SameInputsGiveTheSameReport) {
  const RunResult run = Schedule(Paper(), "rr", 80.0);
  ValidationOptions o;
  const MotionRecord* transfer = FirstOf(run, MotionKind::kTransfer);
  ASSERT_NE(transfer, nullptr);
  WorkcellBox box;
  box.id = "obstacle_1";
  box.size_m = Eigen::Vector3d(0.04, 0.04, 0.04);
  box.pose.position = transfer->poses[transfer->poses.size() / 2].position;
  o.extra_obstacles.push_back(box);
  const ValidationReport a = ValidateSchedule(Paper(), run, Robot(), o);
  const ValidationReport b = ValidateSchedule(Paper(), run, Robot(), o);
  EXPECT_EQ(ValidationReportJson(a), ValidationReportJson(b));
  EXPECT_EQ(JointTrajectoryCsv(a), JointTrajectoryCsv(b));
}

TEST(Validation, ExportedTrajectoryIsTimeOrderedAndWithinLimits) {
  const RunResult run = Schedule(Paper(), "rr", 40.0);
  const ValidationReport r = ValidateSchedule(Paper(), run, Robot());
  const std::string csv = JointTrajectoryCsv(r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("t,lwr_joint_1,", 0), 0u) << line;
  double last = -1.0;
  int rows = 0;
  const Eigen::VectorXd lo = Robot()->lower_limits(), hi = Robot()->upper_limits();
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    std::getline(row, cell, ',');
    const double t = std::stod(cell);
    EXPECT_GT(t, last);
    last = t;
    for (int j = 0; std::getline(row, cell, ','); ++j) {
      const double q = std::stod(cell);
      EXPECT_GE(q, lo[j] - 1e-9);
      EXPECT_LE(q, hi[j] + 1e-9);
    }
    ++rows;
  }
  EXPECT_GT(rows, 100);
}

// With TCP acceleration limits a free move's exported joint trajectory follows its rest-to-rest
// law: the first centimetre takes longer than one in the cruise (0.01 m/s, 0.005 m/s^2: a 2 s
// ramp), and the schedule still validates.
TEST(Validation, FreeMovesAreTimedOnTheirRamps) {
  Scenario sc = Paper();
  sc.limits.linear_accel_m_per_s2 = 0.005;
  const RunResult run = Schedule(sc, "ps", 0.0);
  const ValidationReport r = ValidateSchedule(sc, run, Robot());
  EXPECT_TRUE(r.passed());
  int checked = 0;
  for (const auto& c : r.motions) {
    const MotionRecord& m = run.motions[c.index];
    if (m.kind == MotionKind::kTask || m.kind == MotionKind::kTransfer) continue;
    if (c.status != MotionStatus::kOk || c.trajectory.t.size() < 20) continue;
    const auto& t = c.trajectory.t;
    const std::size_t mid = t.size() / 2;
    // Moves whose rotation sets the speed ramp up within a sample: not these.
    if (FreeMoveLaw(sc.limits, m.poses[0], m.poses[1]).ramp_s < 1.5 * (t[mid + 1] - t[mid]))
      continue;
    EXPECT_GT(t[1] - t[0], 1.5 * (t[mid + 1] - t[mid])) << c.index;
    EXPECT_GT(t.back() - t[t.size() - 2], 1.5 * (t[mid + 1] - t[mid])) << c.index;
    EXPECT_DOUBLE_EQ(t.front(), m.times.front().seconds());
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace robosched
