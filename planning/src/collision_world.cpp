#include "collision_world.hpp"

#include <fcl/broadphase/broadphase_SaP.h>
#include <fcl/broadphase/broadphase_bruteforce.h>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree_array.h>
#include <fcl/broadphase/broadphase_interval_tree.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>

#include "continuous_check.hpp"

namespace robosched::planning::collision {
namespace {

/// A part pair whose distance lower bound exceeds this is not handed to FCL's boolean query:
/// 10 um, four orders above the GJK's tolerance (1e-6 of the shapes' metre scale) and the
/// bound's own slack, so the answer is the one FCL gives.
constexpr double kSurelyApartM = 1e-5;

/// The broadphase's handle of one body. Its box is the body's: the union of its shapes'
/// world boxes, each the rotated local box (FCL's own box of an object would be the bounding
/// sphere's, looser); the callback then tests shape boxes and runs the narrowphase.
class BodyObject : public fcl::CollisionObjectd {
 public:
  BodyObject(const Body& body, int body_index, bool robot_body)
      : fcl::CollisionObjectd(
            std::const_pointer_cast<fcl::CollisionGeometryd>(body.parts.front().geometry)),
        index(body_index),
        robot(robot_body),
        body_(&body) {
    UpdateBox();
  }
  void UpdateBox() {
    aabb.min_ = body_->lo;
    aabb.max_ = body_->hi;
  }
  int index;
  bool robot;

 private:
  const Body* body_;  ///< In the world that built this object.
};

std::unique_ptr<fcl::BroadPhaseCollisionManagerd> MakeManager(Broadphase kind) {
  switch (kind) {
    case Broadphase::kDynamicAabbTreeArray:
      return std::make_unique<fcl::DynamicAABBTreeCollisionManager_Arrayd>();
    case Broadphase::kSweepAndPrune:
      return std::make_unique<fcl::SaPCollisionManagerd>();
    case Broadphase::kIntervalTree:
      return std::make_unique<fcl::IntervalTreeCollisionManagerd>();
    case Broadphase::kBruteForce:
      return std::make_unique<fcl::NaiveCollisionManagerd>();
    case Broadphase::kDynamicAabbTree:
    case Broadphase::kPairList:  // Not asked for: the pair list needs no manager.
    case Broadphase::kAuto:      // Above kPairListMaxObstacles.
      break;
  }
  return std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
}

}  // namespace

/// The FCL managers in use: one for the obstacles' bodies (static until the scene changes),
/// queried with each robot body, and one for the robot's bodies among themselves (refitted
/// per query); null where the pair list serves instead.
struct CollisionWorld::Managers {
  std::vector<std::unique_ptr<BodyObject>> robot_objects, obstacle_objects;
  std::unique_ptr<fcl::BroadPhaseCollisionManagerd> robot, obstacles;
};

CollisionWorld::ManagerSlot::ManagerSlot() = default;
CollisionWorld::ManagerSlot::~ManagerSlot() = default;
CollisionWorld::ManagerSlot::ManagerSlot(const ManagerSlot&) {}
CollisionWorld::ManagerSlot& CollisionWorld::ManagerSlot::operator=(const ManagerSlot& other) {
  if (this != &other) {
    built.reset();
    stale = true;
  }
  return *this;
}

/// What one pass over the pairs collects.
struct CollisionWorld::Query {
  const CollisionWorld* world = nullptr;
  bool stop_at_first = false;
  bool found = false;
  std::vector<BodyPair> hits;  ///< Unless stop_at_first.
};

CollisionWorld::CollisionWorld(std::shared_ptr<const RobotModel> robot_model,
                               const Eigen::Isometry3d& base_pose, CollisionSceneOptions opts)
    : robot(std::move(robot_model)), base(base_pose), options(opts) {
  BuildRobot();
  Rebuild();
}

Body CollisionWorld::MakeRobotBody(
    const std::string& name, BodyKind kind, int link,
    const std::vector<std::pair<Geometry, Eigen::Isometry3d>>& shapes) {
  Body body;
  body.name = name;
  body.kind = kind;
  body.link = link;
  body.entry = acm.Add(name);
  double radius = 0.0;
  for (const auto& [g, origin] : shapes) {
    body.parts.push_back(MakePart(g, origin, "body '" + name + "'"));
    radius = std::max(radius, body.parts.back().radius);
  }
  body.reach = BodyReach(*robot, link, radius);
  body.moves = std::any_of(body.reach.begin(), body.reach.end(), [](double r) { return r > 0; });
  return body;
}

Body CollisionWorld::MakeObstacle(const std::string& id, const Geometry& shape) {
  Body body;
  body.name = id;
  body.kind = BodyKind::kObstacle;
  body.source = shape;
  body.parts.push_back(MakePart(shape, shape.origin, "obstacle '" + id + "'"));
  body.entry = acm.Add(id);
  const Part& part = body.parts.back();
  // FCL's box of the placed shape; both boxes contain the shape, so does their intersection.
  fcl::CollisionObjectd object(std::const_pointer_cast<fcl::CollisionGeometryd>(part.geometry),
                               shape.origin);
  object.computeAABB();
  part.Place(Eigen::Isometry3d::Identity());
  part.lo = object.getAABB().min_.cwiseMax(part.lo);
  part.hi = object.getAABB().max_.cwiseMin(part.hi);
  body.UpdateBox();
  return body;
}

void CollisionWorld::BuildRobot() {
  const auto& links = robot->links();
  for (std::size_t k = 0; k < links.size(); ++k) {
    if (links[k].collision.empty()) continue;
    std::vector<std::pair<Geometry, Eigen::Isometry3d>> shapes;
    for (const Geometry& g : links[k].collision) shapes.emplace_back(g, g.origin);
    robot_bodies.push_back(
        MakeRobotBody(links[k].name, BodyKind::kLink, static_cast<int>(k), shapes));
  }
  const Tool& tool = robot->tool();
  const int tool_link = robot->tool_link();
  if (!tool.collision.empty()) {
    std::vector<std::pair<Geometry, Eigen::Isometry3d>> shapes;
    for (const Geometry& g : tool.collision) shapes.emplace_back(g, g.origin);
    robot_bodies.push_back(MakeRobotBody(kToolBody, BodyKind::kTool, tool_link, shapes));
  }
  // Default allowed pairs: adjacent links; the tool with its link and that link's neighbours.
  const auto allow = [this](const std::string& a, const std::string& b) {
    acm.SetDefault(acm.Add(a), acm.Add(b), true);
  };
  for (const auto& [a, b] : robot->AdjacentLinkPairs()) {
    const std::string& na = links[static_cast<std::size_t>(a)].name;
    const std::string& nb = links[static_cast<std::size_t>(b)].name;
    allow(na, nb);
    if (a == tool_link) allow(kToolBody, nb);
    if (b == tool_link) allow(kToolBody, na);
  }
  if (tool_link >= 0) allow(kToolBody, links[static_cast<std::size_t>(tool_link)].name);
  // The tool link's rigid group: up through fixed joints, then every fixed descendant.
  const auto& joints = robot->joints();
  const auto fixed_parent = [&](int l) {
    const int pj = links[static_cast<std::size_t>(l)].parent_joint;
    return pj >= 0 && joints[static_cast<std::size_t>(pj)].type == JointType::kFixed
               ? joints[static_cast<std::size_t>(pj)].parent_link
               : -1;
  };
  if (tool_link >= 0) {
    int root = tool_link;
    while (fixed_parent(root) >= 0) root = fixed_parent(root);
    for (std::size_t l = 0; l < links.size(); ++l) {
      int r = static_cast<int>(l);
      while (fixed_parent(r) >= 0) r = fixed_parent(r);
      if (r == root) tool_group.insert(static_cast<int>(l));
    }
  }
}

bool CollisionWorld::NameTaken(const std::string& name) const {
  for (const Body& b : robot_bodies) {
    if (b.name == name) return true;
  }
  return FindObstacle(name) >= 0;
}

int CollisionWorld::FindObstacle(const std::string& id) const {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (obstacles[i].name == id) return static_cast<int>(i);
  }
  return -1;
}

int CollisionWorld::RequireObstacle(const std::string& id) const {
  const int i = FindObstacle(id);
  if (i < 0) {
    std::string known;
    for (const Body& b : obstacles) known += (known.empty() ? "" : ", ") + b.name;
    throw CollisionSceneError("unknown obstacle '" + id +
                              "' (known: " + (known.empty() ? "none" : known) + ")");
  }
  return i;
}

void CollisionWorld::Rebuild() {
  obstacle_pairs.clear();
  self_pairs.clear();
  self_reach.clear();
  const std::size_t nr = robot_bodies.size(), no = obstacles.size();
  checked_obstacle_.assign(nr * no, 0);
  checked_self_.assign(nr * nr, 0);
  for (std::size_t a = 0; a < nr; ++a) {
    for (std::size_t o = 0; o < no; ++o) {
      if (!Allowed(robot_bodies[a], obstacles[o])) {
        obstacle_pairs.emplace_back(static_cast<int>(a), static_cast<int>(o));
        checked_obstacle_[a * no + o] = 1;
      }
    }
  }
  for (std::size_t a = 0; a < nr; ++a) {
    for (std::size_t b = a + 1; b < nr; ++b) {
      const Body& ba = robot_bodies[a];
      const Body& bb = robot_bodies[b];
      if (!ba.moves && !bb.moves) continue;  // Rigidly fixed to each other.
      if (!Allowed(ba, bb)) {
        self_pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
        self_reach.push_back(PairReach(*robot, ba, bb));
        checked_self_[a * nr + b] = checked_self_[b * nr + a] = 1;
      }
    }
  }
  managers_.stale = true;
}

void CollisionWorld::CheckQ(const Eigen::VectorXd& q) const {
  if (q.size() != robot->dof()) {
    throw CollisionSceneError("joint vector has " + std::to_string(q.size()) + " values, robot '" +
                              robot->name() + "' has " + std::to_string(robot->dof()) + " joints");
  }
}

void CollisionWorld::Update(const Eigen::VectorXd& q) const {
  robot->ForwardKinematics(q, base, &kinematics_);
  for (const Body& b : robot_bodies) {
    const Eigen::Isometry3d& pose = kinematics_.link_poses[static_cast<std::size_t>(b.link)];
    const Eigen::Matrix3d r = pose.linear();
    const Eigen::Vector3d t = pose.translation();
    for (const Part& p : b.parts) {
      p.world.linear().noalias() = r * p.local.linear();
      p.world.translation().noalias() = r * p.local.translation();
      p.world.translation() += t;
      p.UpdateBox();
    }
    b.UpdateBox();
  }
}

bool CollisionWorld::ObstacleManager() const {
  switch (options.broadphase) {
    case Broadphase::kPairList:
      return false;
    case Broadphase::kAuto:
      return static_cast<int>(obstacles.size()) > kPairListMaxObstacles;
    default:
      return true;
  }
}

bool CollisionWorld::SelfManager() const {
  return options.self_broadphase != Broadphase::kPairList &&
         options.self_broadphase != Broadphase::kAuto;
}

CollisionWorld::Managers& CollisionWorld::managers() const {
  if (managers_.stale || !managers_.built) {
    auto m = std::make_unique<Managers>();
    std::vector<fcl::CollisionObjectd*> robot_objects, obstacle_objects;
    std::vector<bool> in_self_pair(robot_bodies.size(), false);
    for (const auto& [a, b] : self_pairs) {
      in_self_pair[static_cast<std::size_t>(a)] = in_self_pair[static_cast<std::size_t>(b)] = true;
    }
    for (std::size_t b = 0; b < robot_bodies.size(); ++b) {
      m->robot_objects.push_back(
          std::make_unique<BodyObject>(robot_bodies[b], static_cast<int>(b), true));
      // Only bodies of some checked self pair take part in the self check.
      if (in_self_pair[b]) robot_objects.push_back(m->robot_objects.back().get());
    }
    if (SelfManager()) {
      m->robot = MakeManager(options.self_broadphase);
      m->robot->registerObjects(robot_objects);
      m->robot->setup();
    }
    if (ObstacleManager()) {
      for (std::size_t o = 0; o < obstacles.size(); ++o) {
        m->obstacle_objects.push_back(
            std::make_unique<BodyObject>(obstacles[o], static_cast<int>(o), false));
        obstacle_objects.push_back(m->obstacle_objects.back().get());
      }
      m->obstacles = MakeManager(options.broadphase);
      m->obstacles->registerObjects(obstacle_objects);
      m->obstacles->setup();
    }
    managers_.built = std::move(m);
    managers_.stale = false;
    return *managers_.built;
  }
  Managers& m = *managers_.built;
  for (const auto& object : m.robot_objects) object->UpdateBox();
  if (m.robot && !self_pairs.empty()) m.robot->update();
  return m;
}

bool CollisionWorld::Callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* query = static_cast<Query*>(data);
  const CollisionWorld& w = *query->world;
  const auto* b1 = static_cast<const BodyObject*>(o1);
  const auto* b2 = static_cast<const BodyObject*>(o2);
  if (!b1->robot) std::swap(b1, b2);  // b1: a robot body.
  if (!b1->robot) return false;       // Two obstacles: never checked.
  BodyPair pair;
  if (b2->robot) {
    pair = {std::min(b1->index, b2->index), std::max(b1->index, b2->index), true};
    if (pair.a == pair.b ||
        !w.checked_self_[static_cast<std::size_t>(pair.a) * w.robot_bodies.size() +
                         static_cast<std::size_t>(pair.b)]) {
      return false;
    }
  } else {
    pair = {b1->index, b2->index, false};
    if (!w.checked_obstacle_[static_cast<std::size_t>(pair.a) * w.obstacles.size() +
                             static_cast<std::size_t>(pair.b)]) {
      return false;
    }
  }
  return !w.Visit(pair, query);
}

bool CollisionWorld::Visit(const BodyPair& pair, Query* query) const {
  const Body& a = first(pair);
  const Body& b = second(pair);
  if (!BoxesOverlap(a, b) || !CollideBodies(a, b)) return true;
  query->found = true;
  if (query->stop_at_first) return false;
  query->hits.push_back(pair);
  return true;
}

bool CollisionWorld::CollideBodies(const Body& a, const Body& b) const {
  for (const Part& pa : a.parts) {
    for (const Part& pb : b.parts) {
      // Boxes apart, or an analytic bound (a capsule or box test, cheaper than the GJK)
      // proves a gap far above FCL's tolerances: no contact, as FCL would say.
      if (!BoxesOverlap(pa, pb) || PartsApart(pa, pb, kSurelyApartM)) continue;
      bool_result_.clear();
      if (fcl::collide(pa.geometry.get(), pa.world, pb.geometry.get(), pb.world, bool_request_,
                       bool_result_) > 0) {
        return true;
      }
    }
  }
  return false;
}

void CollisionWorld::Collide(Query* query) const {
  query->world = this;
  const bool obstacle_manager = ObstacleManager(), self_manager = SelfManager();
  Managers* m = obstacle_manager || self_manager ? &managers() : nullptr;
  // Each robot body against the obstacles (a manager of the obstacles needs no refit of a
  // robot tree), then the robot's bodies among themselves.
  if (obstacle_manager) {
    for (const auto& object : m->robot_objects) {
      m->obstacles->collide(object.get(), query, &CollisionWorld::Callback);
      if (query->stop_at_first && query->found) return;
    }
  } else {
    for (const auto& [a, o] : obstacle_pairs) {
      if (!BoxesOverlap(robot_bodies[static_cast<std::size_t>(a)],
                        obstacles[static_cast<std::size_t>(o)])) {
        continue;
      }
      if (!Visit({a, o, false}, query)) return;
    }
  }
  if (self_pairs.empty()) return;
  if (self_manager) {
    m->robot->collide(query, &CollisionWorld::Callback);
    return;
  }
  for (const auto& [a, b] : self_pairs) {
    if (!BoxesOverlap(robot_bodies[static_cast<std::size_t>(a)],
                      robot_bodies[static_cast<std::size_t>(b)])) {
      continue;
    }
    if (!Visit({a, b, true}, query)) return;
  }
}

bool CollisionWorld::AnyCollision() const {
  Query query;
  query.stop_at_first = true;
  Collide(&query);
  return query.found;
}

std::vector<BodyPair> CollisionWorld::CollidingPairs() const {
  Query query;
  Collide(&query);
  std::sort(query.hits.begin(), query.hits.end());
  return std::move(query.hits);
}

CollisionReport CollisionWorld::Contact(const BodyPair& pair) const {
  const Body& a = first(pair);
  const Body& b = second(pair);
  CollisionReport report;
  for (const Part& pa : a.parts) {
    for (const Part& pb : b.parts) {
      if (!BoxesOverlap(pa, pb)) continue;
      fcl::CollisionRequestd request(1, true);
      fcl::CollisionResultd result;
      if (fcl::collide(pa.geometry.get(), pa.world, pb.geometry.get(), pb.world, request, result) ==
          0) {
        continue;
      }
      const fcl::Contactd& c = result.getContact(0);
      if (!report.collision || c.penetration_depth > report.penetration_depth_m) {
        report.collision = true;
        report.body_a = a.name;
        report.body_b = b.name;
        report.penetration_depth_m = std::max(0.0, c.penetration_depth);
        report.contact_point = c.pos;
      }
    }
  }
  if (!report.collision) {  // Boolean and contact queries disagree only at grazing contact.
    report.collision = true;
    report.body_a = a.name;
    report.body_b = b.name;
  }
  return report;
}

ClearanceReport CollisionWorld::Clearance() const {
  ClearanceReport report;
  report.distance_m = kInf;
  ForEachPair([&](const Body& a, const Body& b, int, int) {
    for (const Part& pa : a.parts) {
      for (const Part& pb : b.parts) {
        const double d = ExactDistance(pa, pb);
        if (d < report.distance_m) {
          report.distance_m = d;
          report.body_a = a.name;
          report.body_b = b.name;
        }
      }
    }
    return true;
  });
  return report;
}

}  // namespace robosched::planning::collision
