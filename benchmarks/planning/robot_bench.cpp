// Robot model: forward kinematics (all links, TCP only), the TCP Jacobian and IK of the default
// robot (experiments/robots/kuka_lwr4/kuka_lwr4.urdf), and the timing of a joint path under its
// velocity limits (time-optimal with acceleration limits, rest-to-rest trapezoids).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "robosched/common/random.hpp"
#include "robosched/planning/joint_planner.hpp"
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

/// Arg 0: a planned-looking path, 8 seeded configurations of the LWR (sharp turns). Arg 1: a
/// smooth one, 50 waypoints on an arc through the joint space (the IK of a curved TCP path).
std::vector<Eigen::VectorXd> TimingPath(int kind) {
  const auto qs = Configurations();
  if (kind == 0) return std::vector<Eigen::VectorXd>(qs.begin(), qs.begin() + 8);
  std::vector<Eigen::VectorXd> path;
  const Eigen::VectorXd mid = (Lwr().lower_limits() + Lwr().upper_limits()) / 2.0;
  for (int k = 0; k < 50; ++k) {
    const double phi = 1.5 * k / 49.0;
    Eigen::VectorXd q = mid;
    for (int j = 0; j < q.size(); ++j) q[j] += 0.8 * std::sin(phi + 0.7 * j);
    path.push_back(q);
  }
  return path;
}

/// Args: the path (TimingPath) and the sampling step in mrad; 3 rad/s^2 on every joint.
void BM_TimeOptimalParameterize(benchmark::State& state) {
  const RobotModel& r = Lwr();
  const auto path = TimingPath(static_cast<int>(state.range(0)));
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(r.dof(), 3.0);
  robosched::planning::TimeOptimalOptions options;
  options.max_step_rad = static_cast<double>(state.range(1)) * 1e-3;
  double duration = 0;
  for (auto _ : state) {
    const auto t =
        robosched::planning::TimeOptimalParameterize(path, r.velocity_limits(), a, options);
    duration = t.duration_s();
    benchmark::DoNotOptimize(duration);
  }
  state.counters["duration_s"] = duration;
}
BENCHMARK(BM_TimeOptimalParameterize)
    ->Args({0, 10})
    ->Args({0, 2})
    ->Args({1, 10})
    ->Args({1, 2})
    ->Unit(benchmark::kMicrosecond);

/// Arg: the path (TimingPath).
void BM_RestToRestTrapezoids(benchmark::State& state) {
  const RobotModel& r = Lwr();
  const auto path = TimingPath(static_cast<int>(state.range(0)));
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(r.dof(), 3.0);
  double duration = 0;
  for (auto _ : state) {
    const auto t = robosched::planning::RestToRestTrapezoids(path, r.velocity_limits(), a);
    duration = t.duration_s();
    benchmark::DoNotOptimize(duration);
  }
  state.counters["duration_s"] = duration;
}
BENCHMARK(BM_RestToRestTrapezoids)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
