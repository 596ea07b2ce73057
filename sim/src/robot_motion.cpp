#include "robosched/sim/robot_motion.hpp"

#include <algorithm>
#include <cmath>

#include "robosched/sim/workcell_robot.hpp"

namespace robosched {
namespace {

std::array<double, 14> Key(const Pose& a, const Pose& b) {
  return {a.position.x(),    a.position.y(),    a.position.z(),    a.orientation.w(),
          a.orientation.x(), a.orientation.y(), a.orientation.z(), b.position.x(),
          b.position.y(),    b.position.z(),    b.orientation.w(), b.orientation.x(),
          b.orientation.y(), b.orientation.z()};
}

}  // namespace

RobotMotionModel::RobotMotionModel(RobotLimits limits,
                                   std::shared_ptr<const planning::RobotModel> robot,
                                   const Pose& robot_base, Eigen::VectorXd posture)
    : line_(limits),
      robot_(std::move(robot)),
      base_inverse_(robot_base.Inverse()),
      posture_(std::move(posture)),
      joint_accel_(JointAccelerationLimits(limits, *robot_)) {}

double RobotMotionModel::JointTime(const Pose& from, const Pose& to) const {
  const auto key = Key(from, to);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
  }
  // Both ends solved from fixed seeds (the posture, then the start), so the answer does not
  // depend on which moves were asked before.
  double time = -1.0;
  const planning::IkResult a =
      planning::SolveIk(*robot_, (base_inverse_ * from).ToIsometry(), posture_);
  if (a.ok) {
    const planning::IkResult b = planning::SolveIk(*robot_, (base_inverse_ * to).ToIsometry(), a.q);
    if (b.ok) {
      const Eigen::VectorXd v = robot_->velocity_limits();
      time = 0.0;
      if (joint_accel_) {
        // The synchronised rest-to-rest trapezoid of the straight joint move (what
        // planning::TimeOptimalParameterize gives for one segment).
        double rate = 0.0, accel = 0.0;
        for (int j = 0; j < v.size(); ++j) {
          const double d = std::abs(b.q[j] - a.q[j]);
          if (!(d > 0.0)) continue;
          if (v[j] > 0) rate = rate > 0.0 ? std::min(rate, v[j] / d) : v[j] / d;
          const double aj = (*joint_accel_)[j] / d;
          accel = accel > 0.0 ? std::min(accel, aj) : aj;
        }
        if (accel > 0.0) time = RestToRestLaw::Fastest(rate, accel).duration_s;
      } else {
        for (int j = 0; j < v.size(); ++j) {
          if (v[j] > 0) time = std::max(time, std::abs(b.q[j] - a.q[j]) / v[j]);
        }
      }
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  cache_.emplace(key, time);
  return time;
}

std::size_t RobotMotionModel::cache_size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cache_.size();
}

SimTime RobotMotionModel::DoMoveDuration(const Pose& from, const Pose& to) const {
  const SimTime line = line_.MoveDuration(from, to);
  const double joint = JointTime(from, to);
  return joint > line.seconds() ? SimTime::Seconds(joint) : line;
}

SimTime RobotMotionModel::DoStepDuration(const Pose& from, const Pose& to, double demo_dt_s) const {
  const SimTime line = line_.StepDuration(from, to, demo_dt_s);
  const double joint = JointTime(from, to);
  return joint > line.seconds() ? SimTime::Seconds(joint) : line;
}

}  // namespace robosched
