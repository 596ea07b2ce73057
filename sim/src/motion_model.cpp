#include "robosched/sim/motion_model.hpp"

#include <algorithm>

namespace robosched {
namespace {
double FreeMoveSeconds(const RobotLimits& l, const Pose& from, const Pose& to) {
  const double lin =
      l.linear_speed_m_per_s > 0.0 ? TranslationDistance(from, to) / l.linear_speed_m_per_s : 0.0;
  const double ang = l.angular_speed_rad_per_s > 0.0
                         ? RotationDistance(from, to) / l.angular_speed_rad_per_s
                         : 0.0;
  return std::max(lin, ang);
}
}  // namespace

SimTime StraightLineMotionModel::DoMoveDuration(const Pose& from, const Pose& to) const {
  return SimTime::Seconds(FreeMoveSeconds(limits_, from, to));
}

SimTime StraightLineMotionModel::DoStepDuration(const Pose& from, const Pose& to,
                                                double demo_dt_s) const {
  return SimTime::Seconds(std::max(demo_dt_s, FreeMoveSeconds(limits_, from, to)));
}

}  // namespace robosched
