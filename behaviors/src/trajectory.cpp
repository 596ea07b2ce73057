#include "robosched/behaviors/trajectory.hpp"

namespace robosched {

double Trajectory::PathLength() const {
  double sum = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    sum += TranslationDistance(samples[i - 1].pose, samples[i].pose);
  }
  return sum;
}

double Trajectory::RotationLength() const {
  double sum = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    sum += RotationDistance(samples[i - 1].pose, samples[i].pose);
  }
  return sum;
}

double Trajectory::Duration() const {
  return samples.size() < 2 ? 0.0 : samples.back().t_s - samples.front().t_s;
}

}  // namespace robosched
