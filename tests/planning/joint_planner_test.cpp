#include "robosched/planning/joint_planner.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "planning_fixture.hpp"

namespace robosched::planning {
namespace {

using testing::AboveTable;
using testing::At;
using testing::DefaultRobot;
using testing::Q;
using testing::TableScene;

[[maybe_unused]] ::testing::Environment* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new testing::PlanningEnvironment);

/// Table, and a box standing across the straight transfer AboveTable(0.6) -> (-0.6).
CollisionScene BlockedScene() {
  CollisionScene scene = TableScene();
  scene.AddObstacle("box", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.5), At(0.47, 0.0, 0.25)));
  return scene;
}

bool BitEqual(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size() ||
        std::memcmp(a[i].data(), b[i].data(), sizeof(double) * a[i].size()) != 0) {
      return false;
    }
  }
  return true;
}

/// Independent re-check: 1000 discrete samples per trajectory segment, exact geometry, and a
/// positive FCL distance at each.
void ExpectDenselyFree(const CollisionScene& scene, const JointTrajectory& traj) {
  for (std::size_t i = 0; i + 1 < traj.q.size(); ++i) {
    for (int k = 0; k <= 1000; ++k) {
      const Eigen::VectorXd q = traj.q[i] + (k / 1000.0) * (traj.q[i + 1] - traj.q[i]);
      ASSERT_FALSE(scene.InCollision(q)) << "segment " << i << " sample " << k;
      const ClearanceReport c = scene.Clearance(q);
      ASSERT_GT(c.distance_m, 0.0) << c.body_a << " / " << c.body_b;
    }
  }
}

TEST(TimeParameterizeTest, SlowestJointAtItsLimit) {
  const Eigen::VectorXd v = Q({1.0, 2.0});
  const JointTrajectory t = TimeParameterize({Q({0, 0}), Q({1, 1}), Q({1, 1}), Q({1, 5})}, v);
  ASSERT_EQ(t.t.size(), 3u);      // The repeated waypoint is dropped.
  EXPECT_DOUBLE_EQ(t.t[1], 1.0);  // Joint 0: 1 rad at 1 rad/s.
  EXPECT_DOUBLE_EQ(t.t[2], 3.0);  // Joint 1: 4 rad at 2 rad/s.
  EXPECT_TRUE(t.PositionAt(2.0).isApprox(Q({1, 3})));
  const JointTrajectory half = TimeParameterize({Q({0, 0}), Q({1, 1})}, v, {.velocity_scale = 0.5});
  EXPECT_DOUBLE_EQ(half.duration_s(), 2.0);
  EXPECT_THROW(TimeParameterize({Q({0, 0}), Q({1, 1})}, Q({1.0, 0.0})), PlannerError);
  EXPECT_THROW(TimeParameterize({}, v), PlannerError);
}

TEST(TimeParameterizeTest, TrapezoidRespectsVelocityAndAcceleration) {
  const Eigen::VectorXd v = Q({1.0, 0.5});
  const TimingOptions options{.acceleration_rad_per_s2 = 2.0, .sample_dt_s = 0.001};
  const JointTrajectory t = TimeParameterize({Q({0, 0}), Q({2, 0.5}), Q({2.1, 0.5})}, v, options);
  EXPECT_TRUE(t.q.back().isApprox(Q({2.1, 0.5})));
  // Segment 1: joint 0 is critical: 2 rad at 1 rad/s with 2 rad/s^2: 2 + 0.5 s.
  double t_segment = 0;
  for (std::size_t i = 0; i < t.q.size(); ++i) {
    if (t.q[i] == Q({2, 0.5})) t_segment = t.t[i];
  }
  EXPECT_NEAR(t_segment, 2.5, 1e-9);
  double vmax0 = 0, vmax1 = 0;
  std::vector<double> speed;
  for (std::size_t i = 1; i < t.q.size(); ++i) {
    const Eigen::VectorXd qd = (t.q[i] - t.q[i - 1]) / (t.t[i] - t.t[i - 1]);
    vmax0 = std::max(vmax0, std::abs(qd[0]));
    vmax1 = std::max(vmax1, std::abs(qd[1]));
    speed.push_back(qd[0]);
  }
  EXPECT_LE(vmax0, 1.0 + 1e-9);
  EXPECT_LE(vmax1, 0.5 + 1e-9);
  for (std::size_t i = 1; i < speed.size(); ++i) {
    const double dt = t.t[i + 1] - t.t[i - 1];
    EXPECT_LE(std::abs(speed[i] - speed[i - 1]) / (dt / 2), 2.0 * 1.05) << i;
  }
}

// ---- time-optimal parameterisation -----------------------------------------------------------

/// The synchronised rest-to-rest trapezoid of one straight joint move, worked out by hand.
double AnalyticTrapezoid(const Eigen::VectorXd& d, const Eigen::VectorXd& v,
                         const Eigen::VectorXd& a) {
  double rate = 1e300, acc = 1e300;  // on u in [0, 1]
  for (Eigen::Index j = 0; j < d.size(); ++j) {
    if (d[j] == 0.0) continue;
    rate = std::min(rate, v[j] / std::abs(d[j]));
    acc = std::min(acc, a[j] / std::abs(d[j]));
  }
  return rate * rate / acc >= 1.0 ? 2.0 / std::sqrt(acc) : 1.0 / rate + rate / acc;
}

/// Velocity on every interval and acceleration at every sample (the change of the interval
/// velocities over the time between the intervals' midpoints) within the limits; time increasing.
void ExpectWithinLimits(const JointTrajectory& t, const Eigen::VectorXd& v,
                        const Eigen::VectorXd& a) {
  ASSERT_GE(t.t.size(), 2u);
  EXPECT_EQ(t.t.front(), 0.0);
  std::vector<Eigen::VectorXd> qd;
  for (std::size_t i = 1; i < t.q.size(); ++i) {
    ASSERT_GT(t.t[i], t.t[i - 1]) << i;
    qd.push_back((t.q[i] - t.q[i - 1]) / (t.t[i] - t.t[i - 1]));
    for (Eigen::Index j = 0; j < v.size(); ++j)
      ASSERT_LE(std::abs(qd.back()[j]), v[j] * (1 + 1e-9)) << "interval " << i << " joint " << j;
  }
  for (std::size_t i = 1; i < qd.size(); ++i) {
    const double dt = (t.t[i + 1] - t.t[i - 1]) / 2.0;
    for (Eigen::Index j = 0; j < a.size(); ++j) {
      ASSERT_LE(std::abs(qd[i][j] - qd[i - 1][j]) / dt, a[j] * (1 + 1e-6))
          << "sample " << i << " joint " << j;
    }
  }
}

TEST(TimeOptimalParameterizeTest, SingleSegmentIsTheAnalyticTrapezoid) {
  const Eigen::VectorXd v = Q({1.0, 0.5});
  // Joint 0 critical in speed and acceleration: 2 rad at 1 rad/s, 2 rad/s^2: 2 + 0.5 s.
  const JointTrajectory t = TimeOptimalParameterize({Q({0, 0}), Q({2, 0.5})}, v, Q({2, 2}));
  EXPECT_NEAR(t.duration_s(), 2.5, 1e-9);
  EXPECT_TRUE(t.q.back() == Q({2, 0.5}));
  ExpectWithinLimits(t, v, Q({2, 2}));
  // Joint 1 critical in acceleration (0.2 rad/s^2), joint 0 in speed: 2 + 1.25 s.
  EXPECT_NEAR(AnalyticTrapezoid(Q({2, 0.5}), v, Q({2, 0.2})), 3.25, 1e-12);
  EXPECT_NEAR(TimeOptimalParameterize({Q({0, 0}), Q({2, 0.5})}, v, Q({2, 0.2})).duration_s(), 3.25,
              1e-9);
  // A short move never reaches the speed limit: a triangle, 2 sqrt(0.1 / 2) s.
  EXPECT_NEAR(TimeOptimalParameterize({Q({0, 0}), Q({0.1, 0})}, v, Q({2, 2})).duration_s(),
              2.0 * std::sqrt(0.05), 1e-9);
  for (const auto& [d, a] :
       {std::pair{Q({0.3, -0.7}), Q({1, 3})}, std::pair{Q({-3, 1}), Q({5, 1})}}) {
    EXPECT_NEAR(TimeOptimalParameterize({Q({0, 0}), d}, v, a).duration_s(),
                AnalyticTrapezoid(d, v, a), 1e-9);
  }
}

/// A 3-joint path with gentle and sharp turns.
std::vector<Eigen::VectorXd> Zigzag() {
  return {Q({0, 0, 0}),       Q({1, 0.1, 0}),     Q({2, 0.25, 0.05}),   Q({2.2, 1.2, 0.1}),
          Q({1.5, 1.3, 0.6}), Q({1.5, 1.3, 0.6}), Q({0.4, 1.35, 0.65}), Q({0, 0.2, 0})};
}

TEST(TimeOptimalParameterizeTest, LimitsRespectedAtEverySampleAndTimeMonotone) {
  const Eigen::VectorXd v = Q({1.0, 0.8, 1.5});
  const Eigen::VectorXd a = Q({2.0, 1.0, 4.0});
  for (const double step : {0.05, 0.01, 0.002}) {
    const JointTrajectory t = TimeOptimalParameterize(Zigzag(), v, a, {.max_step_rad = step});
    ExpectWithinLimits(t, v, a);
    EXPECT_TRUE(t.q.back() == Zigzag().back());
    // Every sample on the path: between two consecutive waypoints (same direction).
    for (const auto& w : Zigzag()) {
      bool found = false;
      for (const auto& q : t.q) found = found || q == w;
      EXPECT_TRUE(found) << "a waypoint is not a sample";
    }
  }
}

TEST(TimeOptimalParameterizeTest, NeverSlowerThanRestToRestAndFasterThroughGentleTurns) {
  const Eigen::VectorXd v = Q({1.0, 0.8, 1.5});
  const Eigen::VectorXd a = Q({2.0, 1.0, 4.0});
  const double rest = RestToRestTrapezoids(Zigzag(), v, a).duration_s();
  EXPECT_LE(TimeOptimalParameterize(Zigzag(), v, a).duration_s(), rest + 1e-9);
  // Nearly straight: the waypoints are passed at speed, not at rest.
  const std::vector<Eigen::VectorXd> gentle = {Q({0, 0, 0}), Q({1, 0.02, 0}), Q({2, 0.05, 0}),
                                               Q({3, 0.07, 0.01})};
  const double gentle_rest = RestToRestTrapezoids(gentle, v, a).duration_s();
  const JointTrajectory fast = TimeOptimalParameterize(gentle, v, a);
  ExpectWithinLimits(fast, v, a);
  EXPECT_LT(fast.duration_s(), 0.85 * gentle_rest);
  // Straight through split waypoints: the same as one segment.
  EXPECT_NEAR(
      TimeOptimalParameterize({Q({0, 0, 0}), Q({1, 1, 0}), Q({3, 3, 0})}, v, a).duration_s(),
      AnalyticTrapezoid(Q({3, 3, 0}), v, a), 1e-9);
}

TEST(TimeOptimalParameterizeTest, BadInputIsAPlannerError) {
  const Eigen::VectorXd v = Q({1.0, 1.0});
  EXPECT_THROW(TimeOptimalParameterize({Q({0, 0}), Q({1, 1})}, v, Q({1})), PlannerError);
  EXPECT_THROW(TimeOptimalParameterize({Q({0, 0}), Q({1, 1})}, v, Q({1, 0})), PlannerError);
  EXPECT_THROW(TimeOptimalParameterize({}, v, Q({1, 1})), PlannerError);
  EXPECT_THROW(TimeOptimalParameterize({Q({0, 0})}, v, Q({1, 1}), {.max_step_rad = 0}),
               PlannerError);
  const JointTrajectory still = TimeOptimalParameterize({Q({0, 0}), Q({0, 0})}, v, Q({1, 1}));
  EXPECT_EQ(still.duration_s(), 0.0);
}

TEST(PlanCacheTest, KeysUseExactBits) {
  const PlannerOptions o;
  const Eigen::VectorXd a = Q({0.1, 0.2}), b = Q({0.3, 0.4});
  Eigen::VectorXd a2 = a;
  a2[0] = std::nextafter(a2[0], 1.0);
  EXPECT_EQ(PlanCache::Key(1, a, b, o), PlanCache::Key(1, a, b, o));
  EXPECT_NE(PlanCache::Key(1, a, b, o), PlanCache::Key(1, a2, b, o));
  EXPECT_NE(PlanCache::Key(1, a, b, o), PlanCache::Key(2, a, b, o));
  PlannerOptions other = o;
  other.seed = 2;
  EXPECT_NE(PlanCache::Key(1, a, b, o), PlanCache::Key(1, a, b, other));
}

TEST(JointPlannerTest, UnknownPlannerNameListsTheValidOnes) {
  const CollisionScene scene = TableScene();
  try {
    JointPlanner planner(scene, {.planner = "RRTConnected"});
    FAIL() << "expected an error";
  } catch (const PlannerError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'RRTConnected'"), std::string::npos) << what;
    for (const char* name : {"RRTConnect", "RRT", "RRTstar", "PRM", "KPIECE1", "BiTRRT"}) {
      EXPECT_NE(what.find(name), std::string::npos) << name;
    }
  }
}

TEST(JointPlannerTest, FreeMoveIsDirect) {
  const CollisionScene scene = TableScene();
  const JointPlanner planner(scene);
  const PlanResult r = planner.Plan(AboveTable(0.6), AboveTable(-0.6));
  EXPECT_EQ(r.status, PlanStatus::kDirect);
  ASSERT_EQ(r.path.size(), 2u);
}

TEST(JointPlannerTest, ReplanAvoidsTheBoxAndADenseRecheckAgrees) {
  const CollisionScene scene = BlockedScene();
  const Eigen::VectorXd from = AboveTable(0.6), to = AboveTable(-0.6);
  ASSERT_TRUE(scene.CheckMotion(from, to).collision);
  const JointPlanner planner(scene);
  const PlanResult r = planner.Plan(from, to);
  ASSERT_EQ(r.status, PlanStatus::kPlanned) << r.message;
  EXPECT_TRUE(BitEqual({r.path.front(), r.path.back()}, {from, to}));
  EXPECT_GT(r.path.size(), 2u);
  EXPECT_FALSE(scene.CheckPath(r.path).collision);
  const JointTrajectory traj = TimeParameterize(r.path, scene.robot().velocity_limits());
  EXPECT_GT(traj.duration_s(), 0.0);
  ExpectDenselyFree(scene, traj);
}

TEST(JointPlannerTest, EveryPlannerSolvesTheTransferDeterministically) {
  const CollisionScene scene = BlockedScene();
  const Eigen::VectorXd from = AboveTable(0.6), to = AboveTable(-0.6);
  for (const std::string& name : JointPlanner::PlannerNames()) {
    SCOPED_TRACE(name);
    const JointPlanner planner(scene, {.planner = name, .seed = 3, .max_iterations = 5000});
    const PlanResult a = planner.Plan(from, to);
    ASSERT_EQ(a.status, PlanStatus::kPlanned) << a.message;
    EXPECT_FALSE(scene.CheckPath(a.path).collision);
    const PlanResult b = planner.Plan(from, to);
    EXPECT_TRUE(BitEqual(a.path, b.path));
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

TEST(JointPlannerTest, SameSeedSamePlanWhateverRanBefore) {
  const CollisionScene scene = BlockedScene();
  const Eigen::VectorXd from = AboveTable(0.6), to = AboveTable(-0.6);
  const PlanResult first = JointPlanner(scene, {.seed = 11}).Plan(from, to);
  ASSERT_TRUE(first.ok());
  const PlanResult other = JointPlanner(scene, {.seed = 12}).Plan(from, to);
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(BitEqual(first.path, other.path));  // A different seed explores differently.
  (void)JointPlanner(scene, {.planner = "KPIECE1", .seed = 5}).Plan(to, from);
  const CollisionScene copy = scene;
  const PlanResult again = JointPlanner(copy, {.seed = 11}).Plan(from, to);
  EXPECT_TRUE(BitEqual(first.path, again.path));
}

TEST(JointPlannerTest, CacheHitsReturnTheSamePlan) {
  const CollisionScene scene = BlockedScene();
  auto cache = std::make_shared<PlanCache>();
  const JointPlanner cached(scene, {}, cache);
  const Eigen::VectorXd from = AboveTable(0.6), to = AboveTable(-0.6);
  const PlanResult a = cached.Plan(from, to);
  const PlanResult b = cached.Plan(from, to);
  EXPECT_FALSE(a.from_cache);
  EXPECT_TRUE(b.from_cache);
  EXPECT_EQ(cache->hits(), 1u);
  EXPECT_EQ(cache->size(), 1u);
  EXPECT_TRUE(BitEqual(a.path, b.path));
  const PlanResult fresh = JointPlanner(scene).Plan(from, to);
  EXPECT_TRUE(BitEqual(a.path, fresh.path));
  // Another scene geometry is another key.
  CollisionScene moved = scene;
  moved.MoveObstacle("box", At(0.47, 0.02, 0.25));
  const PlanResult c = JointPlanner(moved, {}, cache).Plan(from, to);
  EXPECT_FALSE(c.from_cache);
  EXPECT_EQ(cache->size(), 2u);
}

TEST(JointPlannerTest, InvalidEndsAreStatusValues) {
  CollisionScene scene = BlockedScene();
  const JointPlanner planner(scene);
  const Eigen::VectorXd inside = AboveTable(0.0);  // The gripper is inside the box.
  const PlanResult r = planner.Plan(inside, AboveTable(0.6));
  EXPECT_EQ(r.status, PlanStatus::kStartInvalid);
  EXPECT_NE(r.message.find("'box'"), std::string::npos) << r.message;
  EXPECT_EQ(planner.Plan(AboveTable(0.6), inside).status, PlanStatus::kGoalInvalid);
  EXPECT_THROW(scene.ValidateStartState(inside), CollisionSceneError);
  EXPECT_THROW((void)planner.Plan(Eigen::VectorXd::Zero(3), inside), PlannerError);
}

TEST(SpliceDetourTest, ReplacesOnlyTheCollidingMiddle) {
  const CollisionScene scene = BlockedScene();
  std::vector<Eigen::VectorXd> path;
  for (int i = 0; i <= 12; ++i) path.push_back(AboveTable(0.6 - 0.1 * i));
  const JointPlanner planner(scene);
  const SpliceResult s = SpliceDetour(planner, scene, path, 3, 3);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_TRUE(s.changed);
  EXPECT_GE(s.replaced_begin, 2);
  EXPECT_LE(s.replaced_end, 10);
  EXPECT_FALSE(scene.CheckPath(s.path).collision);
  // The kept waypoints are the original ones, bit for bit.
  for (int i = 0; i <= s.replaced_begin; ++i) EXPECT_TRUE(BitEqual({s.path[i]}, {path[i]}));
  const std::size_t tail = path.size() - static_cast<std::size_t>(s.replaced_end);
  for (std::size_t i = 0; i < tail; ++i) {
    EXPECT_TRUE(BitEqual({s.path[s.path.size() - 1 - i]}, {path[path.size() - 1 - i]}));
  }
  // A collision inside the kept part is refused.
  const SpliceResult refused = SpliceDetour(planner, scene, path, 6, 1);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.message.find("kept"), std::string::npos) << refused.message;
}

}  // namespace
}  // namespace robosched::planning
