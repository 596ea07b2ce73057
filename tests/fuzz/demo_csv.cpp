// Fuzz target: demonstration (trajectory) CSV through learning::ParseTrajectoryCsv
// (docs/learning.md).
#include <cmath>
#include <string>

#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "targets.hpp"

namespace robosched::fuzz {

namespace {

bool Finite(const TrajectorySample& s) {
  return std::isfinite(s.t_s) && s.pose.position.allFinite() &&
         s.pose.orientation.coeffs().allFinite() && std::isfinite(s.gripper);
}

}  // namespace

Outcome FuzzDemoCsv(std::string_view bytes) {
  Trajectory trajectory;
  try {
    trajectory = learning::ParseTrajectoryCsv(std::string(bytes), "fuzz.csv");
  } catch (const InputError&) {
    return Outcome::kRefused;
  }
  // demonstration_io.hpp: at least two samples, strictly increasing finite times, unit
  // quaternions, gripper in [0, 1].
  if (trajectory.size() < 2) BrokenPromise("demo_csv", "accepted fewer than two samples");
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const TrajectorySample& s = trajectory.samples[i];
    if (!Finite(s)) BrokenPromise("demo_csv", "accepted a non-finite value");
    if (i > 0 && !(s.t_s > trajectory.samples[i - 1].t_s))
      BrokenPromise("demo_csv", "accepted non-increasing times");
    if (std::abs(s.pose.orientation.norm() - 1.0) > 1e-9)
      BrokenPromise("demo_csv", "accepted quaternion is not normalised");
    if (s.gripper < 0.0 || s.gripper > 1.0) BrokenPromise("demo_csv", "gripper outside [0, 1]");
  }
  // What robosched writes, it reads back: same samples (times, positions and gripper exactly;
  // quaternions up to re-normalisation).
  Trajectory again;
  try {
    again = learning::ParseTrajectoryCsv(learning::FormatTrajectoryCsv(trajectory), "saved.csv");
  } catch (const InputError& e) {
    BrokenPromise("demo_csv",
                  (std::string("a written trajectory is refused: ") + e.what()).c_str());
  }
  if (again.size() != trajectory.size()) BrokenPromise("demo_csv", "re-read changes the length");
  for (std::size_t i = 0; i < again.size(); ++i) {
    const TrajectorySample& a = trajectory.samples[i];
    const TrajectorySample& b = again.samples[i];
    if (a.t_s != b.t_s || a.pose.position != b.pose.position || a.gripper != b.gripper ||
        (a.pose.orientation.coeffs() - b.pose.orientation.coeffs()).cwiseAbs().maxCoeff() > 1e-12)
      BrokenPromise("demo_csv", "format -> parse changes a sample");
  }
  return Outcome::kAccepted;
}

}  // namespace robosched::fuzz
