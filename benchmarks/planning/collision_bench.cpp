/// @file collision_bench.cpp
/// (a) Full-robot collision checks (kinematics, shape update, broadphase, narrowphase) of
///     the default KUKA LWR 4 against a table and ten objects; target >= 500,000 checks/s.
/// (b) Replanning a blocked transfer in the default workcell (table, six objects, a bin, a
///     box across the straight path): RRTConnect + simplification; target median < 0.5 ms.

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "robosched/common/random.hpp"
#include "robosched/planning/collision_scene.hpp"
#include "robosched/planning/joint_planner.hpp"

namespace robosched::planning {
namespace {

std::shared_ptr<const RobotModel> Robot() {
  static const auto robot = std::make_shared<RobotModel>(RobotModel::LoadUrdf(
      std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/robots/kuka_lwr4/kuka_lwr4.urdf"));
  return robot;
}

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  return pose;
}

Eigen::VectorXd AboveTable(double yaw) {
  Eigen::VectorXd q(7);
  q << yaw, 0.3, 0.0, 1.7, 0.0, 1.14, 0.0;
  return q;
}

/// Table and `objects` 5 cm cubes and cylinders on it, in x 0.25..0.75, y -0.55..0.55.
CollisionScene Workcell(int objects, Broadphase broadphase = CollisionSceneOptions{}.broadphase,
                        Broadphase self_broadphase = CollisionSceneOptions{}.self_broadphase) {
  CollisionSceneOptions options;
  options.broadphase = broadphase;
  options.self_broadphase = self_broadphase;
  CollisionScene scene(Robot(), Eigen::Isometry3d::Identity(), options);
  scene.AddTable("table", 0.0, Eigen::Vector3d(1.6, 1.6, 0.05));
  for (int i = 0; i < objects; ++i) {
    const double x = 0.3 + 0.1 * (i % 5), y = -0.5 + 0.25 * (i / 5) + (i % 2) * 0.05;
    if (i % 2 == 0) {
      scene.AddObstacle("cube_" + std::to_string(i),
                        BoxShape(Eigen::Vector3d(0.05, 0.05, 0.05), At(x, y, 0.025)));
    } else {
      scene.AddObstacle("cylinder_" + std::to_string(i),
                        CylinderShape(0.025, 0.08, At(x, y, 0.04)));
    }
  }
  return scene;
}

/// Configurations spread over the workspace above the table (seeded, portable transform).
std::vector<Eigen::VectorXd> Configurations(int n) {
  Random rng(42);
  const auto uniform = [&rng](double lo, double hi) { return rng.Uniform(lo, hi); };
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q = AboveTable(uniform(-1.5, 1.5));
    for (int j = 1; j < 7; ++j) q[j] += uniform(-0.3, 0.3);
    qs.push_back(q);
  }
  return qs;
}

/// InCollision over 1024 spread configurations, round and round.
void RunChecks(benchmark::State& state, const CollisionScene& scene) {
  const std::vector<Eigen::VectorXd> qs = Configurations(1024);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += scene.InCollision(qs[i++ & 1023]);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["colliding_fraction"] =
      static_cast<double>(hits) / static_cast<double>(state.iterations());
}

void BM_FullRobotCheck(benchmark::State& state) {
  const CollisionScene scene = Workcell(10);
  RunChecks(state, scene);
}
BENCHMARK(BM_FullRobotCheck);

/// The same check with FCL's broadphase managers or the pair list (arguments: Broadphase of
/// the obstacles, of the robot's own shapes), to choose the defaults. Results are identical;
/// only time differs.
void BM_FullRobotCheckBroadphase(benchmark::State& state) {
  const auto kind = static_cast<Broadphase>(state.range(0));
  const auto self_kind = static_cast<Broadphase>(state.range(1));
  const CollisionScene scene = Workcell(10, kind, self_kind);
  RunChecks(state, scene);
  static const char* const kNames[] = {"dynamic_aabb_tree", "dynamic_aabb_tree_array",
                                       "sweep_and_prune",   "interval_tree",
                                       "brute_force",       "pair_list"};
  state.SetLabel(std::string(kNames[state.range(0)]) + " / " + kNames[state.range(1)]);
}
BENCHMARK(BM_FullRobotCheckBroadphase)->ArgsProduct({{0, 1, 2, 3, 4, 5}, {0, 1, 4, 5}});

/// The pair list against the dynamic AABB tree of the obstacles as the workcell fills
/// (arguments: objects on the table, Broadphase of the obstacles; self pairs on the pair
/// list): where they cross is kPairListMaxObstacles.
void BM_FullRobotCheckObstacles(benchmark::State& state) {
  const auto kind = static_cast<Broadphase>(state.range(1));
  const CollisionScene scene =
      Workcell(static_cast<int>(state.range(0)), kind, Broadphase::kPairList);
  RunChecks(state, scene);
  state.SetLabel(kind == Broadphase::kPairList ? "pair_list" : "dynamic_aabb_tree");
}
BENCHMARK(BM_FullRobotCheckObstacles)
    ->ArgsProduct({{0, 2, 5, 10, 20, 40, 80},
                   {static_cast<int>(Broadphase::kPairList),
                    static_cast<int>(Broadphase::kDynamicAabbTree)}});

void BM_CheckMotionTransfer(benchmark::State& state) {
  const CollisionScene scene = Workcell(6);
  const Eigen::VectorXd from = AboveTable(0.8), to = AboveTable(-0.8);
  int samples = 0;
  for (auto _ : state) {
    const MotionReport r = scene.CheckMotion(from, to);
    samples = r.samples;
    benchmark::DoNotOptimize(r.collision);
  }
  state.counters["samples"] = samples;
}
BENCHMARK(BM_CheckMotionTransfer);

void BM_ReplanTransfer(benchmark::State& state) {
  InitializePlanning();
  CollisionScene scene = Workcell(6);
  scene.AddObstacle("bin", BoxShape(Eigen::Vector3d(0.2, 0.2, 0.1), At(0.45, -0.45, 0.05)));
  scene.AddObstacle("wall", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.5), At(0.47, 0.0, 0.25)));
  const Eigen::VectorXd from = AboveTable(0.6), to = AboveTable(-0.6);  // Object -> bin.
  const JointPlanner planner(scene);
  std::size_t waypoints = 0;
  for (auto _ : state) {
    const PlanResult r = planner.Plan(from, to);
    if (r.status != PlanStatus::kPlanned) state.SkipWithError(r.message.c_str());
    waypoints = r.path.size();
  }
  state.counters["waypoints"] = static_cast<double>(waypoints);
}
BENCHMARK(BM_ReplanTransfer)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly();
// The same workload without the fixed repetition count, so --benchmark_repetitions=N applies
// (the target is judged on the median of --benchmark_repetitions=10).
BENCHMARK(BM_ReplanTransfer)
    ->Name("BM_ReplanTransfer_cli_repetitions")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robosched::planning

BENCHMARK_MAIN();
