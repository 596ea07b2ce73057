#include "continuous_check.hpp"

#include <algorithm>
#include <cmath>

#include "collision_world.hpp"

namespace robosched::planning::collision {
namespace {

/// Pairs whose bounding boxes are farther apart than this use the box gap as their clearance
/// bound in the continuous check; closer ones get the analytic bound or an exact distance.
constexpr double kExactDistanceBelowM = 0.05;

/// Movable dofs between `link` and the root.
std::vector<bool> AncestorDofs(const RobotModel& robot, int link) {
  std::vector<bool> dofs(static_cast<std::size_t>(robot.dof()), false);
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  for (int j = links[static_cast<std::size_t>(link)].parent_joint; j >= 0;) {
    const Joint& joint = joints[static_cast<std::size_t>(j)];
    if (joint.dof_index >= 0) dofs[static_cast<std::size_t>(joint.dof_index)] = true;
    j = joint.parent_link >= 0 ? links[static_cast<std::size_t>(joint.parent_link)].parent_joint
                               : -1;
  }
  return dofs;
}

void Hit(const Body& a, const Body& b, double d, double s, double last_free, MotionReport* report) {
  report->collision = true;
  report->fraction = std::min(s, 1.0);
  report->last_free_fraction = last_free;
  report->body_a = a.name;
  report->body_b = b.name;
  report->clearance_m = d;
}

/// Smallest gap between the parts' boxes: a lower bound of the bodies' distance.
double PartGap(const Body& a, const Body& b) {
  const double body_gap = BoxGap(a, b);
  if (body_gap > 0.0) return body_gap;
  double best = kInf;
  for (const Part& pa : a.parts) {
    for (const Part& pb : b.parts) best = std::min(best, BoxGap(pa, pb));
  }
  return best;
}

/// Lower bound of the distance of two bodies: box gaps for far parts, the analytic bound
/// (PartLowerBound) for near ones, and the exact FCL distance where that bound is below
/// the resolution `eps` (so a pair is reported closer than it only on an exact distance).
double ClearanceBound(const Body& a, const Body& b, double eps) {
  const double body_gap = BoxGap(a, b);
  if (body_gap > kExactDistanceBelowM) return body_gap;
  double best = kInf;
  for (const Part& pa : a.parts) {
    for (const Part& pb : b.parts) {
      const double gap = BoxGap(pa, pb);
      double d = gap > kExactDistanceBelowM ? gap : std::max(gap, PartLowerBound(pa, pb));
      if (d < eps) d = ExactDistance(pa, pb);
      best = std::min(best, d);
      if (best <= 0.0) return best;
    }
  }
  return best;
}

struct Candidate {
  double step;  ///< Clearance bound / rate.
  double rate;
  const Body* a;
  const Body* b;
  bool exact;
};

}  // namespace

std::vector<double> BodyReach(const RobotModel& robot, int link, double radius) {
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  std::vector<double> reach(static_cast<std::size_t>(robot.dof()), 0.0);
  double chain = radius;
  for (int j = links[static_cast<std::size_t>(link)].parent_joint; j >= 0;) {
    const Joint& joint = joints[static_cast<std::size_t>(j)];
    if (joint.dof_index >= 0) {
      reach[static_cast<std::size_t>(joint.dof_index)] =
          joint.type == JointType::kPrismatic ? 1.0 : chain;
    }
    chain += joint.origin.translation().norm();
    if (joint.type == JointType::kPrismatic) {
      chain += std::max(std::abs(joint.lower), std::abs(joint.upper));
    }
    j = joint.parent_link >= 0 ? links[static_cast<std::size_t>(joint.parent_link)].parent_joint
                               : -1;
  }
  return reach;
}

std::vector<double> PairReach(const RobotModel& robot, const Body& a, const Body& b) {
  const std::vector<bool> da = AncestorDofs(robot, a.link), db = AncestorDofs(robot, b.link);
  std::vector<double> reach(da.size(), 0.0);
  for (std::size_t j = 0; j < da.size(); ++j) {
    if (da[j] && !db[j]) reach[j] += a.reach[j];
    if (db[j] && !da[j]) reach[j] += b.reach[j];
  }
  return reach;
}

void CheckSegment(const CollisionWorld& world, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                  MotionReport* report) {
  const Eigen::VectorXd dq = q1 - q0;
  std::vector<double> motion_bound(world.robot_bodies.size(), 0.0);
  for (std::size_t b = 0; b < world.robot_bodies.size(); ++b) {
    double d = 0.0;
    for (Eigen::Index j = 0; j < dq.size(); ++j) {
      d += std::abs(dq[j]) * world.robot_bodies[b].reach[static_cast<std::size_t>(j)];
    }
    motion_bound[b] = d;
  }
  std::vector<double> self_bound(world.self_pairs.size(), 0.0);
  for (std::size_t k = 0; k < world.self_pairs.size(); ++k) {
    double d = 0.0;
    for (Eigen::Index j = 0; j < dq.size(); ++j) {
      d += std::abs(dq[j]) * world.self_reach[k][static_cast<std::size_t>(j)];
    }
    self_bound[k] = d;
  }
  const double eps = world.options.motion_clearance_m;
  std::vector<Candidate> candidates;
  double s = 0.0, last_free = 0.0;
  Eigen::VectorXd q(q0.size());
  for (int samples = 1;; ++samples) {
    if (s >= 1.0) {
      q = q1;
    } else {
      q = q0 + s * dq;
    }
    world.Update(q);
    // Pass 1: a cheap lower bound (box gaps) per pair; exact distances where it is below
    // the resolution. Pairs that do not move relative to each other (bound 0) keep their
    // distance, so they are checked at the first sample only.
    candidates.clear();
    bool hit = false;
    world.ForEachPair([&](const Body& a, const Body& b, int ia, int ib) {
      // ia >= 0: robot body ia against an obstacle; else self pair ib.
      const std::vector<double>& bounds = ia >= 0 ? motion_bound : self_bound;
      const double rate = bounds[static_cast<std::size_t>(std::max(ia, ib))];
      if (rate == 0.0 && samples > 1) return true;
      double d = PartGap(a, b);
      bool exact = false;
      if (d < eps) {
        d = ClearanceBound(a, b, eps);
        exact = true;
        if (d < eps) {
          hit = true;
          Hit(a, b, d, s, samples == 1 ? 0.0 : last_free, report);
          return false;
        }
      }
      if (rate > 0.0) candidates.push_back({d / rate, rate, &a, &b, exact});
      return true;
    });
    report->samples += 1;
    if (hit || s >= 1.0) return;
    // Pass 2: the step is the smallest d / rate. Refine the smallest cheap bounds with exact
    // distances (never smaller) until the smallest is exact or reaches the segment's end.
    double step = kInf;
    for (;;) {
      auto best = candidates.end();
      for (auto it = candidates.begin(); it != candidates.end(); ++it) {
        if (best == candidates.end() || it->step < best->step) best = it;
      }
      if (best == candidates.end()) break;
      if (best->exact || best->step >= 1.0 - s) {
        step = best->step;
        break;
      }
      best->step = std::max(best->step, ClearanceBound(*best->a, *best->b, eps) / best->rate);
      best->exact = true;
    }
    last_free = s;
    s = std::min(1.0, s + step);
  }
}

double MotionBound(const CollisionWorld& world, const Eigen::VectorXd& q0,
                   const Eigen::VectorXd& q1) {
  double best = 0.0;
  for (const Body& b : world.robot_bodies) {
    double d = 0.0;
    for (Eigen::Index j = 0; j < q0.size(); ++j) {
      d += std::abs(q1[j] - q0[j]) * b.reach[static_cast<std::size_t>(j)];
    }
    best = std::max(best, d);
  }
  return best;
}

}  // namespace robosched::planning::collision
