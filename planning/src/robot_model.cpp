#include "robosched/planning/robot_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "robot_model_data.hpp"

namespace robosched::planning {

using fk::Step;

Step fk::MakeStep(const Joint& j) {
  Step st;
  st.parent = j.parent_link;
  st.child = j.child_link;
  st.dof = j.dof_index;
  st.type = j.type;
  st.r0 = j.origin.linear();
  st.t0 = j.origin.translation();
  st.origin_rotation_identity = st.r0.isIdentity(1e-15);
  st.axis = j.axis;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(std::abs(j.axis[k]) - 1.0) < 1e-15) {
      st.unit_axis = k;
      st.axis_sign = j.axis[k] > 0 ? 1.0 : -1.0;
    }
  }
  return st;
}

namespace {

/// Rotation by angle q about the unit axis a (Rodrigues), written out to stay allocation-free.
inline Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& a, double q) {
  const double c = std::cos(q), s = std::sin(q), v = 1.0 - c;
  Eigen::Matrix3d r;
  r << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return r;
}

/// parent * origin * motion(q), into `child` (which must not alias `parent`).
inline void ComposeStep(const Step& st, const double* q, const Eigen::Isometry3d& parent,
                        Eigen::Isometry3d* child) {
  Eigen::Matrix3d r;
  if (st.origin_rotation_identity) {
    r = parent.linear();
  } else {
    r.noalias() = parent.linear() * st.r0;
  }
  child->translation() = parent.translation() + parent.linear() * st.t0;
  auto out = child->linear();
  switch (st.type) {
    case JointType::kRevolute:
    case JointType::kContinuous: {
      if (st.unit_axis < 0) {
        out.noalias() = r * AxisRotation(st.axis, q[st.dof]);
        break;
      }
      const double angle = st.axis_sign * q[st.dof];
      const double c = std::cos(angle), s = std::sin(angle);
      // r * R_axis(angle), touching only the two columns the rotation mixes.
      const int a = (st.unit_axis + 1) % 3, b = (st.unit_axis + 2) % 3;
      out.col(st.unit_axis) = r.col(st.unit_axis);
      out.col(a) = c * r.col(a) + s * r.col(b);
      out.col(b) = c * r.col(b) - s * r.col(a);
      break;
    }
    case JointType::kPrismatic:
      out = r;
      child->translation() += r * (st.axis * q[st.dof]);
      break;
    case JointType::kFixed:
      out = r;
      break;
  }
}

}  // namespace

const std::string& RobotModel::name() const { return data_->name; }
int RobotModel::dof() const { return static_cast<int>(data_->movable.size()); }
const std::vector<Link>& RobotModel::links() const { return data_->links; }
const std::vector<Joint>& RobotModel::joints() const { return data_->joints; }
const std::vector<int>& RobotModel::movable_joints() const { return data_->movable; }
int RobotModel::LinkIndex(const std::string& name) const {
  const auto it = data_->link_index.find(name);
  return it == data_->link_index.end() ? -1 : it->second;
}
int RobotModel::tool_link() const { return data_->tool_link; }
const Tool& RobotModel::tool() const { return data_->tool; }
Eigen::VectorXd RobotModel::lower_limits() const { return data_->lower; }
Eigen::VectorXd RobotModel::upper_limits() const { return data_->upper; }
Eigen::VectorXd RobotModel::velocity_limits() const { return data_->velocity; }
std::vector<std::string> RobotModel::warnings() const { return data_->warnings; }
const std::string& RobotModel::source() const { return data_->source; }

void RobotModel::CheckSize(const Eigen::VectorXd& q) const {
  if (q.size() != dof()) {
    throw std::invalid_argument(
        fmt::format("robot '{}': expected {} joint values, got {}", data_->name, dof(), q.size()));
  }
}

void RobotModel::ForwardKinematics(const Eigen::VectorXd& q,
                                   std::vector<Eigen::Isometry3d>* link_poses) const {
  ForwardKinematicsFrom(q, Eigen::Isometry3d::Identity(), link_poses);
}

void RobotModel::ForwardKinematics(const Eigen::VectorXd& q, const Eigen::Isometry3d& root_pose,
                                   KinematicsWorkspace* workspace) const {
  ForwardKinematicsFrom(q, root_pose, &workspace->link_poses);
}

void RobotModel::ForwardKinematicsFrom(const Eigen::VectorXd& q, const Eigen::Isometry3d& root_pose,
                                       std::vector<Eigen::Isometry3d>* link_poses) const {
  CheckSize(q);
  const Data& d = *data_;
  if (link_poses->size() != d.links.size()) link_poses->resize(d.links.size());
  auto& poses = *link_poses;
  poses[0] = root_pose;
  const double* qd = q.data();
  for (const Step& st : d.steps) {
    ComposeStep(st, qd, poses[static_cast<std::size_t>(st.parent)],
                &poses[static_cast<std::size_t>(st.child)]);
  }
}

Eigen::Isometry3d RobotModel::LinkPose(const Eigen::VectorXd& q, int link) const {
  CheckSize(q);
  if (link < 0 || link >= static_cast<int>(data_->links.size())) {
    throw std::out_of_range(
        fmt::format("robot '{}': link index {} out of range", data_->name, link));
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int j : data_->chain[static_cast<std::size_t>(link)]) {
    const Eigen::Isometry3d parent = t;
    ComposeStep(data_->steps[static_cast<std::size_t>(j)], q.data(), parent, &t);
  }
  return t;
}

Eigen::Isometry3d RobotModel::TcpPose(const Eigen::VectorXd& q) const {
  return LinkPose(q, data_->tool_link) * data_->tool.tcp;
}

void RobotModel::TcpJacobian(const Eigen::VectorXd& q, Eigen::Isometry3d* tcp,
                             Eigen::Matrix<double, 6, Eigen::Dynamic>* jacobian) const {
  CheckSize(q);
  auto& jac = *jacobian;
  if (jac.cols() != dof()) jac.resize(6, dof());
  jac.setZero();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // First pass: store each movable joint's world axis (rows 3-5) and origin (rows 0-2).
  for (int ji : data_->chain[static_cast<std::size_t>(data_->tool_link)]) {
    const Joint& j = data_->joints[static_cast<std::size_t>(ji)];
    const Eigen::Isometry3d parent = t;
    ComposeStep(data_->steps[static_cast<std::size_t>(ji)], q.data(), parent, &t);
    if (j.type == JointType::kFixed) continue;
    const Eigen::Vector3d axis = t.linear() * j.axis;
    jac.block<3, 1>(3, j.dof_index) = axis;
    // The joint origin: for prismatic joints the motion does not matter (axis only).
    jac.block<3, 1>(0, j.dof_index) =
        parent.translation() + parent.linear() * j.origin.translation();
    if (j.type == JointType::kPrismatic) jac.block<3, 1>(0, j.dof_index).setZero();
  }
  *tcp = t * data_->tool.tcp;
  const Eigen::Vector3d p = tcp->translation();
  for (int ji : data_->chain[static_cast<std::size_t>(data_->tool_link)]) {
    const Joint& j = data_->joints[static_cast<std::size_t>(ji)];
    if (j.type == JointType::kFixed) continue;
    const Eigen::Vector3d axis = jac.block<3, 1>(3, j.dof_index);
    if (j.type == JointType::kPrismatic) {
      jac.block<3, 1>(0, j.dof_index) = axis;
      jac.block<3, 1>(3, j.dof_index).setZero();
    } else {
      const Eigen::Vector3d origin = jac.block<3, 1>(0, j.dof_index);
      jac.block<3, 1>(0, j.dof_index) = axis.cross(p - origin);
    }
  }
}

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::TcpJacobian(const Eigen::VectorXd& q) const {
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, dof());
  Eigen::Isometry3d tcp;
  TcpJacobian(q, &tcp, &jac);
  return jac;
}

bool RobotModel::WithinLimits(const Eigen::VectorXd& q, double tolerance) const {
  CheckSize(q);
  for (int k = 0; k < dof(); ++k) {
    const Joint& j =
        data_->joints[static_cast<std::size_t>(data_->movable[static_cast<std::size_t>(k)])];
    if (j.type == JointType::kContinuous) continue;
    if (!(q[k] >= j.lower - tolerance && q[k] <= j.upper + tolerance)) return false;
  }
  return true;
}

std::vector<std::pair<int, int>> RobotModel::AdjacentLinkPairs() const {
  // Rigid groups: links joined by fixed joints.
  const std::size_t n = data_->links.size();
  std::vector<int> group(n);
  for (std::size_t l = 0; l < n; ++l) {
    const int pj = data_->links[l].parent_joint;
    group[l] = (pj >= 0 && data_->joints[static_cast<std::size_t>(pj)].type == JointType::kFixed)
                   ? group[static_cast<std::size_t>(
                         data_->joints[static_cast<std::size_t>(pj)].parent_link)]
                   : static_cast<int>(l);
  }
  std::set<std::pair<int, int>> groups_joined;
  for (const Joint& j : data_->joints) {
    const int a = group[static_cast<std::size_t>(j.parent_link)];
    const int b = group[static_cast<std::size_t>(j.child_link)];
    if (a != b) groups_joined.emplace(std::min(a, b), std::max(a, b));
  }
  std::vector<std::pair<int, int>> out;
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const int ga = group[a], gb = group[b];
      if (ga == gb || groups_joined.count({std::min(ga, gb), std::max(ga, gb)}) > 0) {
        out.emplace_back(static_cast<int>(a), static_cast<int>(b));
      }
    }
  }
  return out;
}

}  // namespace robosched::planning
