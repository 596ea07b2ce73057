#include "robosched/planning/collision_scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "collision_world.hpp"
#include "continuous_check.hpp"
#include "scene_hash.hpp"

namespace robosched::planning {

using collision::Body;
using collision::BodyKind;
using collision::BodyPair;

struct CollisionScene::Impl : collision::CollisionWorld {
  using CollisionWorld::CollisionWorld;
};

CollisionScene::CollisionScene(std::shared_ptr<const RobotModel> robot,
                               const Eigen::Isometry3d& base_pose, CollisionSceneOptions options) {
  if (!robot) throw CollisionSceneError("CollisionScene needs a robot model");
  if (!(options.motion_clearance_m > 0.0) || !std::isfinite(options.motion_clearance_m)) {
    throw CollisionSceneError("motion_clearance_m must be positive, got " +
                              std::to_string(options.motion_clearance_m));
  }
  collision::CheckFinite(base_pose, "robot base");
  impl_ = std::make_unique<Impl>(std::move(robot), base_pose, options);
}
CollisionScene::~CollisionScene() = default;
CollisionScene::CollisionScene(CollisionScene&&) noexcept = default;
CollisionScene& CollisionScene::operator=(CollisionScene&&) noexcept = default;

CollisionScene::CollisionScene(const CollisionScene& other)
    : impl_(std::make_unique<Impl>(*other.impl_)) {}

CollisionScene& CollisionScene::operator=(const CollisionScene& other) {
  if (this != &other) *this = CollisionScene(other);
  return *this;
}

const RobotModel& CollisionScene::robot() const { return *impl_->robot; }
const Eigen::Isometry3d& CollisionScene::base_pose() const { return impl_->base; }
const CollisionSceneOptions& CollisionScene::options() const { return impl_->options; }

std::vector<std::string> CollisionScene::robot_body_names() const {
  std::vector<std::string> names;
  for (const Body& b : impl_->robot_bodies) names.push_back(b.name);
  return names;
}

void CollisionScene::AddObstacle(const std::string& id, const Geometry& shape) {
  if (id.empty()) throw CollisionSceneError("obstacle id must not be empty");
  if (impl_->NameTaken(id)) {
    throw CollisionSceneError("obstacle id '" + id + "' is already used by another body");
  }
  impl_->obstacles.push_back(impl_->MakeObstacle(id, shape));
  impl_->Rebuild();
}

void CollisionScene::AddTable(const std::string& id, double top_z, const Eigen::Vector3d& size_m,
                              const Eigen::Vector2d& center_xy) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(center_xy.x(), center_xy.y(), top_z - size_m.z() / 2.0);
  AddObstacle(id, BoxShape(size_m, pose));
  impl_->tables.insert(id);
  // Robot links that never move may touch the table.
  const int table = impl_->acm.Find(id);
  for (const Body& b : impl_->robot_bodies) {
    if (b.kind == BodyKind::kLink && !b.moves) impl_->acm.SetDefault(b.entry, table, true);
  }
  impl_->Rebuild();
}

void CollisionScene::MoveObstacle(const std::string& id, const Eigen::Isometry3d& pose) {
  Body& body = impl_->obstacles[static_cast<std::size_t>(impl_->RequireObstacle(id))];
  Geometry shape = body.source;
  shape.origin = pose;
  body = impl_->MakeObstacle(id, shape);  // New geometry: copies of the scene share the old one.
  impl_->GeometryChanged();
}

void CollisionScene::RemoveObstacle(const std::string& id) {
  const int index = impl_->RequireObstacle(id);
  if (impl_->tables.erase(id) > 0) {  // The static links' table pairs go with the table.
    const int table = impl_->obstacles[static_cast<std::size_t>(index)].entry;
    for (const Body& link : impl_->robot_bodies) {
      if (link.kind == BodyKind::kLink && !link.moves) {
        impl_->acm.SetDefault(link.entry, table, false);
      }
    }
  }
  impl_->obstacles.erase(impl_->obstacles.begin() + index);
  impl_->Rebuild();
}

bool CollisionScene::HasObstacle(const std::string& id) const {
  return impl_->FindObstacle(id) >= 0;
}

std::vector<std::string> CollisionScene::obstacle_ids() const {
  std::vector<std::string> ids;
  for (const Body& b : impl_->obstacles) ids.push_back(b.name);
  return ids;
}

const Geometry& CollisionScene::obstacle(const std::string& id) const {
  return impl_->obstacles[static_cast<std::size_t>(impl_->RequireObstacle(id))].source;
}

void CollisionScene::AttachObject(const std::string& id, const Geometry& shape,
                                  const std::vector<std::string>& ignored_bodies) {
  DetachObject();
  if (id.empty()) throw CollisionSceneError("held object id must not be empty");
  if (impl_->NameTaken(id)) {
    throw CollisionSceneError("held object id '" + id + "' is already used by another body");
  }
  const int tool_link = impl_->robot->tool_link();
  Body body = impl_->MakeRobotBody(id, BodyKind::kHeld, tool_link,
                                   {{shape, impl_->robot->tool().tcp * shape.origin}});
  body.source = shape;
  body.ignored = ignored_bodies;
  // The held object may touch the tool, the links rigidly fixed to the tool link (the
  // gripper links) and the bodies named here.
  auto& acm = impl_->acm;
  for (const Body& other : impl_->robot_bodies) {
    if (other.kind == BodyKind::kTool ||
        (other.kind == BodyKind::kLink && impl_->tool_group.count(other.link) > 0)) {
      acm.SetDefault(body.entry, other.entry, true);
    }
  }
  for (const std::string& name : ignored_bodies) {
    if (!name.empty() && name != id) acm.SetDefault(body.entry, acm.Add(name), true);
  }
  impl_->robot_bodies.push_back(std::move(body));
  impl_->Rebuild();
}

void CollisionScene::AttachObstacle(const std::string& id, const Eigen::VectorXd& q,
                                    const std::vector<std::string>& ignored_bodies) {
  impl_->CheckQ(q);
  Geometry shape = obstacle(id);
  const Eigen::Isometry3d tcp = impl_->base * impl_->robot->TcpPose(q);
  shape.origin = tcp.inverse() * shape.origin;
  RemoveObstacle(id);
  AttachObject(id, shape, ignored_bodies);
}

void CollisionScene::DetachObject() {
  if (impl_->held_index() < 0) return;
  impl_->acm.ClearDefaults(impl_->robot_bodies.back().entry);
  impl_->robot_bodies.pop_back();
  impl_->Rebuild();
}

void CollisionScene::PlaceHeldObject(const Eigen::VectorXd& q) {
  if (impl_->held_index() < 0) throw CollisionSceneError("PlaceHeldObject: nothing is held");
  impl_->CheckQ(q);
  const Body held = impl_->robot_bodies.back();
  Geometry shape = held.source;
  shape.origin = impl_->base * impl_->robot->TcpPose(q) * shape.origin;
  DetachObject();
  AddObstacle(held.name, shape);
}

bool CollisionScene::has_held_object() const { return impl_->held_index() >= 0; }

const std::string& CollisionScene::held_object_id() const {
  static const std::string kNone;
  return impl_->held_index() >= 0 ? impl_->robot_bodies.back().name : kNone;
}

void CollisionScene::AllowCollision(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty() || a == b) {
    throw CollisionSceneError("AllowCollision needs two different body names, got '" + a +
                              "' and '" + b + "'");
  }
  impl_->acm.Allow(a, b);
  impl_->Rebuild();
}

void CollisionScene::DisallowCollision(const std::string& a, const std::string& b) {
  impl_->acm.Disallow(a, b);
  impl_->Rebuild();
}

void CollisionScene::AllowCollisions(const AllowedCollisionMatrix& pairs) {
  for (const auto& [a, b] : pairs.ExplicitPairs()) impl_->acm.Allow(a, b);
  impl_->Rebuild();
}

const AllowedCollisionMatrix& CollisionScene::allowed_collisions() const { return impl_->acm; }

bool CollisionScene::IsCollisionAllowed(const std::string& a, const std::string& b) const {
  const Body* ba = nullptr;
  const Body* bb = nullptr;
  for (const auto* list : {&impl_->robot_bodies, &impl_->obstacles}) {
    for (const Body& body : *list) {
      if (body.name == a) ba = &body;
      if (body.name == b) bb = &body;
    }
  }
  if (ba && bb) {
    if (ba->kind == BodyKind::kObstacle && bb->kind == BodyKind::kObstacle) return true;
    return impl_->Allowed(*ba, *bb);
  }
  return impl_->acm.IsAllowed(a, b);
}

bool CollisionScene::InCollision(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  return impl_->AnyCollision();
}

CollisionReport CollisionScene::CheckState(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  const std::vector<BodyPair> pairs = impl_->CollidingPairs();
  return pairs.empty() ? CollisionReport{} : impl_->Contact(pairs.front());
}

std::vector<CollisionReport> CollisionScene::AllContacts(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  std::vector<CollisionReport> reports;
  for (const BodyPair& pair : impl_->CollidingPairs()) reports.push_back(impl_->Contact(pair));
  return reports;
}

ClearanceReport CollisionScene::Clearance(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  return impl_->Clearance();
}

MotionReport CollisionScene::CheckMotion(const Eigen::VectorXd& q0,
                                         const Eigen::VectorXd& q1) const {
  impl_->CheckQ(q0);
  impl_->CheckQ(q1);
  MotionReport report;
  collision::CheckSegment(*impl_, q0, q1, &report);
  report.segment = report.collision ? 0 : -1;
  report.path_position = report.collision ? report.fraction : 1.0;
  return report;
}

MotionReport CollisionScene::CheckPath(const std::vector<Eigen::VectorXd>& path) const {
  MotionReport report;
  if (path.empty()) return report;
  if (path.size() == 1) {
    const CollisionReport state = CheckState(path.front());
    report.samples = 1;
    report.path_position = 0.0;
    if (state.collision) {
      report.collision = true;
      report.segment = 0;
      report.fraction = 0.0;
      report.last_free_fraction = 0.0;
      report.body_a = state.body_a;
      report.body_b = state.body_b;
      report.clearance_m = -state.penetration_depth_m;
    }
    return report;
  }
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    impl_->CheckQ(path[i]);
    impl_->CheckQ(path[i + 1]);
    MotionReport segment;
    collision::CheckSegment(*impl_, path[i], path[i + 1], &segment);
    report.samples += segment.samples;
    if (segment.collision) {
      const int samples = report.samples;
      report = segment;
      report.samples = samples;
      report.segment = static_cast<int>(i);
      report.path_position = static_cast<double>(i) + segment.fraction;
      return report;
    }
  }
  report.path_position = static_cast<double>(path.size() - 1);
  return report;
}

void CollisionScene::ValidateStartState(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  if (!impl_->robot->WithinLimits(q)) {
    std::ostringstream out;
    out << "start configuration is outside the joint limits of robot '" << impl_->robot->name()
        << "':";
    const Eigen::VectorXd lo = impl_->robot->lower_limits(), hi = impl_->robot->upper_limits();
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      if (q[j] < lo[j] - 1e-9 || q[j] > hi[j] + 1e-9) {
        out << " joint " << j << " = " << q[j] << " not in [" << lo[j] << ", " << hi[j] << "];";
      }
    }
    throw CollisionSceneError(out.str());
  }
  const std::vector<CollisionReport> contacts = AllContacts(q);
  if (contacts.empty()) return;
  std::ostringstream out;
  out << "start configuration is in collision:";
  for (const CollisionReport& c : contacts) {
    out << " '" << c.body_a << "' intersects '" << c.body_b << "' (depth " << c.penetration_depth_m
        << " m at [" << c.contact_point.x() << ", " << c.contact_point.y() << ", "
        << c.contact_point.z() << "]);";
  }
  throw CollisionSceneError(out.str());
}

double CollisionScene::MotionBound(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1) const {
  impl_->CheckQ(q0);
  impl_->CheckQ(q1);
  return collision::MotionBound(*impl_, q0, q1);
}

std::uint64_t CollisionScene::GeometryHash() const { return collision::SceneHash(*impl_); }

}  // namespace robosched::planning
