// Settling one placement with the Bullet model. BM_SettleTenBodies: a 5 cm cube released 3 mm
// above a deploy slot, with ten bodies in the world (table, a static deploy-area box, eight
// static scene objects); BM_SettleTenBodies/1 makes the eight scene objects dynamic.
// BM_SettleStack: a cube stacked on a dynamic cube. Counters: steps per settle.

#include <benchmark/benchmark.h>

#include "robosched/sim/placement.hpp"

namespace robosched {
namespace {

PhysicsBody Box(const std::string& id, const Eigen::Vector3d& extents, double x, double y, double z,
                bool dynamic) {
  PhysicsBody b;
  b.id = id;
  b.shape = Shape::Box(extents);
  b.pose.position = Eigen::Vector3d(x, y, z);
  b.dynamic = dynamic;
  return b;
}

PlacementRequest TenBodies(bool dynamic_objects) {
  PlacementRequest r;
  // A deploy-area plate, 2 cm thick, top at z = 0.02.
  r.world.push_back(Box("deploy_plate", {0.4, 0.1, 0.02}, 0.35, -0.05, 0.01, false));
  for (int i = 0; i < 8; ++i) {
    PhysicsBody b = Box("obj" + std::to_string(i), {0.05, 0.05, 0.05}, 0.3 + 0.07 * (i % 4),
                        0.15 + 0.1 * (i / 4), 0.025, dynamic_objects);
    if (i % 3 == 1) {
      b.shape = Shape::Cylinder(0.03, 0.06);
      b.pose.position.z() = 0.03;
    }
    r.world.push_back(b);
  }
  r.target.position = Eigen::Vector3d(0.25, -0.05, 0.045);
  r.object = Box("held", {0.05, 0.05, 0.05}, 0.25, -0.05, 0.048, true);
  return r;  // Table + 9 world bodies + the object: ten bodies besides the object's support.
}

void BM_SettleTenBodies(benchmark::State& state) {
  const PlacementRequest r = TenBodies(state.range(0) != 0);
  const BulletPlacementModel model;
  int steps = 0;
  bool stable = true;
  for (auto _ : state) {
    const PlacementResult res = model.Settle(r);
    benchmark::DoNotOptimize(res.settled.position.data());
    steps = res.steps;
    stable = stable && res.stable();
  }
  state.counters["steps"] = steps;
  state.counters["stable"] = stable ? 1 : 0;
}
BENCHMARK(BM_SettleTenBodies)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_SettleStack(benchmark::State& state) {
  PlacementRequest r;
  r.world.push_back(Box("lower", {0.05, 0.05, 0.05}, 0.3, 0.0, 0.025, true));
  r.target.position = Eigen::Vector3d(0.3, 0.0, 0.075);
  r.object = Box("upper", {0.05, 0.05, 0.05}, 0.3, 0.0, 0.078, true);
  const BulletPlacementModel model;
  int steps = 0;
  for (auto _ : state) {
    const PlacementResult res = model.Settle(r);
    benchmark::DoNotOptimize(res.settled.position.data());
    steps = res.steps;
  }
  state.counters["steps"] = steps;
}
BENCHMARK(BM_SettleStack)->Unit(benchmark::kMicrosecond);

void BM_KeepModel(benchmark::State& state) {
  const PlacementRequest r = TenBodies(false);
  const KeepPlacementModel model;
  for (auto _ : state) benchmark::DoNotOptimize(model.Settle(r).settled.position.data());
}
BENCHMARK(BM_KeepModel);

}  // namespace
}  // namespace robosched
BENCHMARK_MAIN();
