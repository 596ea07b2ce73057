// Damped-least-squares inverse kinematics with joint-limit clamping (active set) and a
// null-space posture term for redundant arms. See docs/robot-model.md.
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "robosched/common/random.hpp"
#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {
namespace {

using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

void ValidateOptions(const RobotModel& robot, const IkOptions& o) {
  auto bad = [](const std::string& what) {
    throw std::invalid_argument(fmt::format("IkOptions: {}", what));
  };
  if (o.max_iterations <= 0)
    bad(fmt::format("max_iterations must be > 0, got {}", o.max_iterations));
  if (!(o.position_tolerance_m > 0.0)) bad("position_tolerance_m must be > 0");
  if (!(o.orientation_tolerance_rad > 0.0)) bad("orientation_tolerance_rad must be > 0");
  if (!(o.damping >= 0.0)) bad("damping must be >= 0");
  if (!(o.posture_gain >= 0.0)) bad("posture_gain must be >= 0");
  if (!(o.max_step_rad > 0.0)) bad("max_step_rad must be > 0");
  if (o.restarts < 0) bad("restarts must be >= 0");
  if (o.posture.size() != 0 && o.posture.size() != robot.dof()) {
    bad(fmt::format("posture has {} values, the robot has {} joints", o.posture.size(),
                    robot.dof()));
  }
}

/// Pose error target - current: position (m) and rotation vector (rad), both in the root frame.
Vector6d PoseError(const Eigen::Isometry3d& target, const Eigen::Isometry3d& current) {
  Vector6d e;
  e.head<3>() = target.translation() - current.translation();
  const Eigen::AngleAxisd aa(target.linear() * current.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

/// Which joints IK may clamp: revolute and prismatic (continuous joints are unbounded).
std::vector<bool> Bounded(const RobotModel& robot) {
  std::vector<bool> b;
  for (int ji : robot.movable_joints()) {
    b.push_back(robot.joints()[static_cast<std::size_t>(ji)].type != JointType::kContinuous);
  }
  return b;
}

struct Solver {
  const RobotModel& robot;
  const IkOptions& options;
  Eigen::VectorXd lower, upper, posture;
  std::vector<bool> bounded;
  // Workspace, reused across iterations and starts.
  Jacobian jac, jac_free;
  Eigen::Isometry3d tcp;

  Solver(const RobotModel& r, const IkOptions& o)
      : robot(r),
        options(o),
        lower(r.lower_limits()),
        upper(r.upper_limits()),
        bounded(Bounded(r)),
        jac(6, r.dof()),
        jac_free(6, r.dof()) {
    posture = o.posture.size() == r.dof() ? o.posture : Eigen::VectorXd((lower + upper) / 2.0);
    for (int k = 0; k < r.dof(); ++k) {
      if (!bounded[static_cast<std::size_t>(k)] && o.posture.size() == 0) posture[k] = 0.0;
    }
  }

  void Clamp(Eigen::VectorXd* q, bool limits) const {
    if (!limits) return;
    for (int k = 0; k < q->size(); ++k) {
      if (bounded[static_cast<std::size_t>(k)]) (*q)[k] = std::clamp((*q)[k], lower[k], upper[k]);
    }
  }

  /// One damped-least-squares run from `seed`; `limits` false ignores the joint limits.
  IkResult Run(const Eigen::Isometry3d& target, const Eigen::VectorXd& seed, bool limits) {
    const int n = robot.dof();
    IkResult r;
    r.q = seed;
    Clamp(&r.q, limits);
    double lambda = std::max(options.damping, 1e-9);
    const double lambda_min = std::max(options.damping * 1e-2, 1e-6);
    constexpr double kLambdaMax = 1.0;
    robot.TcpJacobian(r.q, &tcp, &jac);
    Vector6d e = PoseError(target, tcp);
    Eigen::VectorXd dq(n), q_new(n), null_pull(n);
    std::vector<bool> locked(static_cast<std::size_t>(n));
    for (r.iterations = 0; r.iterations < options.max_iterations; ++r.iterations) {
      r.position_error_m = e.head<3>().norm();
      r.orientation_error_rad = e.tail<3>().norm();
      if (r.position_error_m <= options.position_tolerance_m &&
          r.orientation_error_rad <= options.orientation_tolerance_rad) {
        r.ok = true;
        return r;
      }
      std::fill(locked.begin(), locked.end(), false);
      // Active set: a joint at its limit whose step points outward is taken out and the step
      // solved again without it.
      for (int pass = 0; pass <= n; ++pass) {
        jac_free = jac;
        for (int k = 0; k < n; ++k) {
          if (locked[static_cast<std::size_t>(k)]) jac_free.col(k).setZero();
        }
        Eigen::Matrix<double, 6, 6> a = jac_free * jac_free.transpose();
        a.diagonal().array() += lambda * lambda;
        const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(a);
        dq.noalias() = jac_free.transpose() * ldlt.solve(e);
        if (n > 6 && options.posture_gain > 0.0) {
          null_pull = options.posture_gain * (posture - r.q);
          for (int k = 0; k < n; ++k) {
            if (locked[static_cast<std::size_t>(k)]) null_pull[k] = 0.0;
          }
          // (I - J+ J) pull, with the damped pseudo-inverse J+ = J^T (J J^T + l^2 I)^-1.
          const Vector6d jp = jac_free * null_pull;
          dq += null_pull - jac_free.transpose() * ldlt.solve(jp);
        }
        for (int k = 0; k < n; ++k) {
          if (locked[static_cast<std::size_t>(k)]) dq[k] = 0.0;
        }
        bool changed = false;
        if (limits) {
          for (int k = 0; k < n; ++k) {
            const std::size_t ks = static_cast<std::size_t>(k);
            if (!bounded[ks] || locked[ks]) continue;
            const bool at_lower = r.q[k] <= lower[k] + 1e-12 && dq[k] < 0.0;
            const bool at_upper = r.q[k] >= upper[k] - 1e-12 && dq[k] > 0.0;
            if (at_lower || at_upper) {
              locked[ks] = true;
              changed = true;
            }
          }
        }
        if (!changed) break;
      }
      const double biggest = dq.cwiseAbs().maxCoeff();
      if (biggest > options.max_step_rad) dq *= options.max_step_rad / biggest;
      q_new = r.q + dq;
      Clamp(&q_new, limits);
      robot.TcpJacobian(q_new, &tcp, &jac);
      const Vector6d e_new = PoseError(target, tcp);
      if (e_new.squaredNorm() < e.squaredNorm() || lambda >= kLambdaMax) {
        r.q = q_new;
        e = e_new;
        lambda = std::max(lambda * 0.5, lambda_min);
      } else {
        lambda = std::min(lambda * 4.0, kLambdaMax);
        robot.TcpJacobian(r.q, &tcp, &jac);  // Back to the Jacobian at r.q.
      }
    }
    r.position_error_m = e.head<3>().norm();
    r.orientation_error_rad = e.tail<3>().norm();
    r.ok = r.position_error_m <= options.position_tolerance_m &&
           r.orientation_error_rad <= options.orientation_tolerance_rad;
    return r;
  }
};

double Score(const IkResult& r) {
  return r.position_error_m * r.position_error_m +
         r.orientation_error_rad * r.orientation_error_rad;
}

/// Upper bound on how far the TCP can be from the first movable joint's origin.
double ReachBound(const RobotModel& robot, Eigen::Vector3d* base) {
  const auto& joints = robot.joints();
  std::vector<int> chain;
  for (int l = robot.tool_link(); l > 0;) {
    const int pj = robot.links()[static_cast<std::size_t>(l)].parent_joint;
    chain.push_back(pj);
    l = joints[static_cast<std::size_t>(pj)].parent_link;
  }
  std::reverse(chain.begin(), chain.end());
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  double reach = robot.tool().tcp.translation().norm();
  bool started = false;
  for (int ji : chain) {
    const Joint& j = joints[static_cast<std::size_t>(ji)];
    if (!started) {
      t = t * j.origin;
      if (j.type != JointType::kFixed) {
        started = true;
        *base = t.translation();
        if (j.type == JointType::kPrismatic)
          reach += std::max(std::abs(j.lower), std::abs(j.upper));
      }
      continue;
    }
    reach += j.origin.translation().norm();
    if (j.type == JointType::kPrismatic) reach += std::max(std::abs(j.lower), std::abs(j.upper));
  }
  if (!started) *base = Eigen::Vector3d::Zero();
  return reach;
}

std::string LimitReport(const RobotModel& robot, const Eigen::VectorXd& q) {
  std::string out;
  for (int k = 0; k < robot.dof(); ++k) {
    const Joint& j = robot.joints()[static_cast<std::size_t>(
        robot.movable_joints()[static_cast<std::size_t>(k)])];
    if (j.type == JointType::kContinuous) continue;
    if (q[k] < j.lower - 1e-9 || q[k] > j.upper + 1e-9) {
      out += fmt::format("{}{} needs {:.4f} (limits {:.4f}..{:.4f})", out.empty() ? "" : ", ",
                         j.name, q[k], j.lower, j.upper);
    }
  }
  return out;
}

IkResult SolveImpl(const RobotModel& robot, const Eigen::Isometry3d& target,
                   const Eigen::VectorXd& seed, const IkOptions& options, int restarts) {
  Solver solver(robot, options);
  IkResult best = solver.Run(target, seed, true);
  if (best.ok) return best;
  Random rng(0x5eed1c0ffeeULL);
  for (int k = 0; k < restarts; ++k) {
    Eigen::VectorXd start = solver.posture;
    if (k > 0) {
      for (int i = 0; i < robot.dof(); ++i) {
        const double lo =
            solver.bounded[static_cast<std::size_t>(i)] ? solver.lower[i] : -std::numbers::pi;
        const double hi =
            solver.bounded[static_cast<std::size_t>(i)] ? solver.upper[i] : std::numbers::pi;
        start[i] = lo + (hi - lo) * (0.1 + 0.8 * rng.Uniform01());
      }
    }
    IkResult r = solver.Run(target, start, true);
    if (r.ok) {
      r.iterations += best.iterations;
      return r;
    }
    if (Score(r) < Score(best)) best = std::move(r);
  }
  // Why did it fail? Too far for any configuration, reachable only outside the limits, or not
  // found (a pose near the workspace boundary or a singularity).
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  const double reach = ReachBound(robot, &base);
  const double distance = (target.translation() - base).norm();
  if (distance > reach) {
    best.message = fmt::format(
        "pose out of reach: the target is {:.4f} m from the first joint, the arm reaches at most "
        "{:.4f} m",
        distance, reach);
    return best;
  }
  IkResult free = solver.Run(target, best.q, false);
  if (!free.ok) free = solver.Run(target, seed, false);
  if (free.ok && !robot.WithinLimits(free.q)) {
    best.message = fmt::format(
        "pose reachable only outside the joint limits: {}; closest within limits is {:.2e} m / "
        "{:.2e} rad away",
        LimitReport(robot, free.q), best.position_error_m, best.orientation_error_rad);
    return best;
  }
  best.message = fmt::format(
      "pose out of reach: no solution found after {} starts; the closest TCP pose is {:.2e} m / "
      "{:.2e} rad away (tolerances {:.1e} m / {:.1e} rad)",
      restarts + 1, best.position_error_m, best.orientation_error_rad, options.position_tolerance_m,
      options.orientation_tolerance_rad);
  return best;
}

}  // namespace

IkResult SolveIk(const RobotModel& robot, const Eigen::Isometry3d& target,
                 const Eigen::VectorXd& seed, const IkOptions& options) {
  ValidateOptions(robot, options);
  if (seed.size() != robot.dof()) {
    throw std::invalid_argument(fmt::format("SolveIk: seed has {} values, robot '{}' has {} joints",
                                            seed.size(), robot.name(), robot.dof()));
  }
  return SolveImpl(robot, target, seed, options, options.restarts);
}

PathIkResult SolvePathIk(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& path,
                         const Eigen::VectorXd& seed, const IkOptions& options) {
  ValidateOptions(robot, options);
  if (seed.size() != robot.dof()) {
    throw std::invalid_argument(
        fmt::format("SolvePathIk: seed has {} values, robot '{}' has {} joints", seed.size(),
                    robot.name(), robot.dof()));
  }
  PathIkResult out;
  Eigen::VectorXd previous = seed;
  for (std::size_t i = 0; i < path.size(); ++i) {
    IkResult r = SolveImpl(robot, path[i], previous, options, i == 0 ? options.restarts : 0);
    if (!r.ok) {
      out.failed_index = static_cast<int>(i);
      out.message = fmt::format("path sample {} of {}: {}", i, path.size(), r.message);
      return out;
    }
    previous = r.q;
    out.q.push_back(std::move(r.q));
  }
  out.ok = true;
  return out;
}

}  // namespace robosched::planning
