// Robot model: forward kinematics (all links, TCP only), the TCP Jacobian and IK of the default
// robot (experiments/robots/kuka_lwr4/kuka_lwr4.urdf).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "robosched/common/random.hpp"
#include "robosched/planning/robot_model.hpp"

namespace {

using robosched::planning::IkResult;
using robosched::planning::RobotModel;

const RobotModel& Lwr() {
  static const RobotModel robot = RobotModel::LoadUrdf(
      std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/robots/kuka_lwr4/kuka_lwr4.urdf");
  return robot;
}

/// 1024 seeded configurations within the limits (53-bit uniform, portable).
std::vector<Eigen::VectorXd> Configurations() {
  const RobotModel& r = Lwr();
  robosched::Random rng(7);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 1024; ++i) {
    Eigen::VectorXd q(r.dof());
    for (int k = 0; k < r.dof(); ++k) {
      q[k] = r.lower_limits()[k] + (r.upper_limits()[k] - r.lower_limits()[k]) * rng.Uniform01();
    }
    qs.push_back(q);
  }
  return qs;
}

void BM_ForwardKinematicsAllLinks(benchmark::State& state) {
  const RobotModel& r = Lwr();
  const auto qs = Configurations();
  std::vector<Eigen::Isometry3d> poses;
  std::size_t i = 0;
  for (auto _ : state) {
    r.ForwardKinematics(qs[i++ & 1023], &poses);
    benchmark::DoNotOptimize(poses.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ForwardKinematicsAllLinks);

void BM_TcpPose(benchmark::State& state) {
  const RobotModel& r = Lwr();
  const auto qs = Configurations();
  std::size_t i = 0;
  for (auto _ : state) {
    Eigen::Isometry3d t = r.TcpPose(qs[i++ & 1023]);
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_TcpPose);

void BM_TcpJacobian(benchmark::State& state) {
  const RobotModel& r = Lwr();
  const auto qs = Configurations();
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, r.dof());
  Eigen::Isometry3d tcp;
  std::size_t i = 0;
  for (auto _ : state) {
    r.TcpJacobian(qs[i++ & 1023], &tcp, &jac);
    benchmark::DoNotOptimize(jac.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TcpJacobian);

/// IK from a seed 0.2 rad away from a solution (a path step or a replanning query).
void BM_SolveIkNearSeed(benchmark::State& state) {
  const RobotModel& r = Lwr();
  const auto qs = Configurations();
  std::vector<Eigen::Isometry3d> targets;
  std::vector<Eigen::VectorXd> seeds;
  for (const auto& q : qs) {
    targets.push_back(r.TcpPose(q));
    seeds.push_back(q + 0.2 * Eigen::VectorXd::Ones(r.dof()));
  }
  std::size_t i = 0;
  std::int64_t iterations = 0, failures = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 1023;
    const IkResult res = robosched::planning::SolveIk(r, targets[k], seeds[k]);
    iterations += res.iterations;
    failures += res.ok ? 0 : 1;
    benchmark::DoNotOptimize(res.q.data());
  }
  state.counters["iters/solve"] =
      benchmark::Counter(static_cast<double>(iterations) / static_cast<double>(state.iterations()));
  state.counters["failures"] = static_cast<double>(failures);
}
BENCHMARK(BM_SolveIkNearSeed)->Unit(benchmark::kMicrosecond);

/// IK of a pointing-down workcell pose from the ready posture.
void BM_SolveIkWorkcell(benchmark::State& state) {
  const RobotModel& r = Lwr();
  Eigen::VectorXd ready(7);
  ready << 0, 0.5, 0, 1.5, 0, 3.14159265358979 - 2.0, 0;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() = Eigen::Quaterniond(0, 1, 0, 0).toRotationMatrix();
  target.translation() = Eigen::Vector3d(0.55, -0.25, 0.05);
  for (auto _ : state) {
    const IkResult res = robosched::planning::SolveIk(r, target, ready);
    benchmark::DoNotOptimize(res.q.data());
  }
}
BENCHMARK(BM_SolveIkWorkcell)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
