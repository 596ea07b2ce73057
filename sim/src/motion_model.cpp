#include "robosched/sim/motion_model.hpp"

#include <algorithm>
#include <cmath>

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

/// Tightens `bound` (a limit on the normalised coordinate, <= 0: none) with `limit` / `span`.
void Tighten(double* bound, double limit, double span) {
  if (!(limit > 0.0) || !(span > 0.0)) return;
  const double b = limit / span;
  *bound = *bound > 0.0 ? std::min(*bound, b) : b;
}
}  // namespace

RestToRestLaw RestToRestLaw::Fastest(double rate, double accel) {
  RestToRestLaw law;
  if (!(accel > 0.0)) {
    if (rate > 0.0) law.duration_s = 1.0 / rate;
    return law;
  }
  law.accel = accel;
  const double triangle = std::sqrt(1.0 / accel);  // ramp time of the triangle
  if (!(rate > 0.0) || rate * rate / accel >= 1.0) {
    law.ramp_s = triangle;
    law.duration_s = 2.0 * triangle;
  } else {
    law.ramp_s = rate / accel;
    law.duration_s = 1.0 / rate + law.ramp_s;
  }
  return law;
}

RestToRestLaw RestToRestLaw::StretchedTo(double duration) const {
  RestToRestLaw law;
  law.duration_s = duration;
  if (duration_s > 0.0 && accel > 0.0) {
    const double k = duration / duration_s;
    law.ramp_s = ramp_s * k;
    law.accel = accel / (k * k);
  }
  return law;
}

double RestToRestLaw::FractionAt(double t) const {
  if (!(duration_s > 0.0) || t >= duration_s) return 1.0;
  if (t <= 0.0) return 0.0;
  if (!(accel > 0.0)) return t / duration_s;
  if (t <= ramp_s) return 0.5 * accel * t * t;
  if (t >= duration_s - ramp_s) {
    const double r = duration_s - t;
    return 1.0 - 0.5 * accel * r * r;
  }
  return 0.5 * accel * ramp_s * ramp_s + accel * ramp_s * (t - ramp_s);
}

double RestToRestLaw::TimeAt(double u) const {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return duration_s;
  if (!(accel > 0.0)) return u * duration_s;
  const double ur = 0.5 * accel * ramp_s * ramp_s;
  if (u <= ur) return std::sqrt(2.0 * u / accel);
  if (u >= 1.0 - ur) return duration_s - std::sqrt(2.0 * (1.0 - u) / accel);
  return ramp_s + (u - ur) / (accel * ramp_s);
}

RestToRestLaw FreeMoveLaw(const RobotLimits& l, const Pose& from, const Pose& to) {
  if (!l.accelerated()) {
    RestToRestLaw law;
    law.duration_s = FreeMoveSeconds(l, from, to);
    return law;
  }
  const double d = TranslationDistance(from, to);
  const double theta = RotationDistance(from, to);
  double rate = 0.0, accel = 0.0;
  Tighten(&rate, l.linear_speed_m_per_s, d);
  Tighten(&rate, l.angular_speed_rad_per_s, theta);
  Tighten(&accel, l.linear_accel_m_per_s2, d);
  Tighten(&accel, l.angular_accel_rad_per_s2, theta);
  if (!(d > 0.0) && !(theta > 0.0)) return {};
  return RestToRestLaw::Fastest(rate, accel);
}

double RampSeconds(const RobotLimits& l, const Pose& from, const Pose& to, double step_s) {
  if (!(step_s > 0.0)) return 0.0;
  double ramp = 0.0;
  if (l.linear_accel_m_per_s2 > 0.0)
    ramp = std::max(ramp, TranslationDistance(from, to) / step_s / l.linear_accel_m_per_s2);
  if (l.angular_accel_rad_per_s2 > 0.0)
    ramp = std::max(ramp, RotationDistance(from, to) / step_s / l.angular_accel_rad_per_s2);
  return ramp;
}

SimTime StraightLineMotionModel::DoMoveDuration(const Pose& from, const Pose& to) const {
  return SimTime::Seconds(FreeMoveLaw(limits_, from, to).duration_s);
}

SimTime StraightLineMotionModel::DoStepDuration(const Pose& from, const Pose& to,
                                                double demo_dt_s) const {
  return SimTime::Seconds(std::max(demo_dt_s, FreeMoveSeconds(limits_, from, to)));
}

}  // namespace robosched
