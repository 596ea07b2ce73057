#include "robosched/planning/collision_scene.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

namespace robosched::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Pairs whose bounding boxes are farther apart than this use the box gap as their clearance
/// bound in the continuous check; closer ones get an exact FCL distance.
constexpr double kExactDistanceBelowM = 0.05;
constexpr const char* kToolBody = "tool";

/// One shape in the frame of whatever drives it (a link, or the world for obstacles).
struct Part {
  std::shared_ptr<const fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_center = Eigen::Vector3d::Zero();  ///< Bounding box in the shape frame.
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< Largest distance of a shape point from the driving frame's origin.
  /// Enclosing capsule (cylinders, spheres): every shape point lies within `cap_radius` of
  /// the segment from -cap_half to +cap_half along the shape frame's z axis.
  bool capsule = false;
  double cap_half = 0.0, cap_radius = 0.0;
  // World state, updated per query (scratch of the const queries).
  mutable fcl::Transform3d world = fcl::Transform3d::Identity();
  mutable Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();

  void Place(const Eigen::Isometry3d& frame) const {
    world = frame * local;
    const Eigen::Vector3d c = world * box_center;
    const Eigen::Vector3d h = world.linear().cwiseAbs() * box_half;
    lo = c - h;
    hi = c + h;
  }
};

enum class BodyKind { kLink, kTool, kHeld, kObstacle };

struct Body {
  std::string name;
  BodyKind kind = BodyKind::kLink;
  int link = -1;  ///< Driving link (robot bodies).
  std::vector<Part> parts;
  std::vector<double> reach;  ///< Per dof: R_bj of the header comment (0: joint does not move b).
  bool moves = false;
  Geometry source;  ///< Obstacles and the held object: the shape as given (pose in world/TCP).
  std::shared_ptr<fcl::CollisionObjectd> object;  ///< Obstacles: FCL object for its AABB.
  std::vector<std::string> ignored;               ///< Held object: bodies it may touch.
  mutable Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< AABB.

  void UpdateBox() const {
    lo = parts.front().lo;
    hi = parts.front().hi;
    for (const Part& p : parts) {
      lo = lo.cwiseMin(p.lo);
      hi = hi.cwiseMax(p.hi);
    }
  }
};

/// One joint of the scene's own forward kinematics (rotations about a coordinate axis, the
/// usual case, avoid the general Rodrigues product).
struct FkJoint {
  int parent = -1, child = -1, dof = -1;
  JointType type = JointType::kFixed;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< Origin rotation.
  bool rotation_identity = true;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  int coordinate_axis = -1;  ///< 0, 1, 2 when axis = +-unit vector, else -1.
  double sign = 1.0;
};

template <typename A, typename B>
double BoxGap(const A& a, const B& b) {
  double sq = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max(a.lo[i] - b.hi[i], b.lo[i] - a.hi[i]);
    if (g > 0.0) sq += g * g;
  }
  return std::sqrt(sq);
}

template <typename A, typename B>
bool BoxesOverlap(const A& a, const B& b) {
  return a.lo.x() <= b.hi.x() && b.lo.x() <= a.hi.x() && a.lo.y() <= b.hi.y() &&
         b.lo.y() <= a.hi.y() && a.lo.z() <= b.hi.z() && b.lo.z() <= a.hi.z();
}

/// Safety margin subtracted from the analytic lower bounds below: covers floating-point
/// rounding of their few dozen operations (relative error ~1e-15 on metre-sized inputs).
constexpr double kBoundSlackM = 1e-9;

/// Distance of point p from segment [a, b].
double PointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

/// Lower bound (exact up to rounding) of the distance between segments [p0, p1], [q0, q1].
/// |p(s) - q(t)|^2 is a convex quadratic on [0, 1]^2: its minimum is at the interior critical
/// point, where it equals the distance of the two lines (|r . n| / |n|, n = d1 x d2), or on
/// the boundary, where it is the smallest endpoint-to-segment distance. The line distance
/// never exceeds the segment distance, so where the critical point cannot be located
/// reliably (nearly parallel segments) the smaller of the two is returned.
double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const double boundary =
      std::min(std::min(PointSegmentDistance(p0, q0, q1), PointSegmentDistance(p1, q0, q1)),
               std::min(PointSegmentDistance(q0, p0, p1), PointSegmentDistance(q1, p0, p1)));
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm();
  const Eigen::Vector3d n = d1.cross(d2);
  const double n2 = n.squaredNorm();  // = a e - (d1 . d2)^2.
  if (!(n2 > 0.0)) return boundary;   // Parallel (or a point): the boundary holds the minimum.
  const double line = std::abs(r.dot(n)) / std::sqrt(n2);
  if (n2 < 1e-6 * a * e) return std::min(line, boundary);  // Nearly parallel.
  const double b = d1.dot(d2), c = d1.dot(r), f = d2.dot(r);
  const double s = (b * f - c * e) / n2, t = (a * f - b * c) / n2;
  const bool inside = s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0;
  return inside ? std::min(line, boundary) : boundary;
}

/// Distance between segment [p0, p1] and the box of half sizes `h` centred at `c` with axes
/// the columns of `rot`. In the box frame g(t) = sum_i max(0, |x_i(t)| - h_i)^2 with
/// x(t) = u0 + t (u1 - u0) is convex and quadratic between the (at most 6) parameters where
/// some x_i(t) = +-h_i; the minimum is found exactly piece by piece.
double SegmentBoxDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& c, const Eigen::Matrix3d& rot,
                          const Eigen::Vector3d& h) {
  const Eigen::Vector3d u0 = rot.transpose() * (p0 - c);
  const Eigen::Vector3d e = rot.transpose() * (p1 - p0);
  double ts[8];
  int n = 0;
  ts[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (e[i] == 0.0) continue;
    for (const double side : {h[i], -h[i]}) {
      const double t = (side - u0[i]) / e[i];
      if (t > 0.0 && t < 1.0) ts[n++] = t;
    }
  }
  ts[n++] = 1.0;
  for (int k = 2; k + 1 < n; ++k) {  // Insertion sort of the breakpoints ts[1 .. n-2].
    for (int m = k; m > 1 && ts[m - 1] > ts[m]; --m) std::swap(ts[m - 1], ts[m]);
  }
  double best = kInf;
  for (int k = 0; k + 1 < n; ++k) {
    const double ta = ts[k], tb = ts[k + 1];
    const double tm = 0.5 * (ta + tb);
    double qa = 0.0, qb = 0.0;  // g = qa t^2 + qb t + const on [ta, tb].
    double off[3];
    bool active[3];
    for (int i = 0; i < 3; ++i) {
      const double x = u0[i] + tm * e[i];
      active[i] = x > h[i] || x < -h[i];
      off[i] = u0[i] - (x > h[i] ? h[i] : -h[i]);
      if (!active[i]) continue;
      qa += e[i] * e[i];
      qb += 2.0 * off[i] * e[i];
    }
    const double t = qa > 0.0 ? std::clamp(-qb / (2.0 * qa), ta, tb) : ta;
    double g = 0.0;
    for (int i = 0; i < 3; ++i) {
      if (!active[i]) continue;
      const double v = off[i] + t * e[i];
      g += v * v;
    }
    best = std::min(best, g);
    if (best == 0.0) break;
  }
  return std::sqrt(best);
}

/// Largest gap of the two oriented boxes' projections on the 15 separating-axis candidates
/// (3 + 3 face normals, 9 edge cross products): <= their distance, since projecting on a
/// unit vector never lengthens x - y. <= 0 when no axis separates them.
double ObbGap(const Eigen::Vector3d& ca, const Eigen::Matrix3d& ra, const Eigen::Vector3d& ha,
              const Eigen::Vector3d& cb, const Eigen::Matrix3d& rb, const Eigen::Vector3d& hb,
              bool edge_axes) {
  const Eigen::Vector3d d = cb - ca;
  double best = -kInf;
  const auto axis = [&](const Eigen::Vector3d& l) {
    const double pa = ha[0] * std::abs(l.dot(ra.col(0))) + ha[1] * std::abs(l.dot(ra.col(1))) +
                      ha[2] * std::abs(l.dot(ra.col(2)));
    const double pb = hb[0] * std::abs(l.dot(rb.col(0))) + hb[1] * std::abs(l.dot(rb.col(1))) +
                      hb[2] * std::abs(l.dot(rb.col(2)));
    best = std::max(best, std::abs(l.dot(d)) - pa - pb);
  };
  for (int i = 0; i < 3; ++i) axis(ra.col(i));
  for (int i = 0; i < 3; ++i) axis(rb.col(i));
  if (!edge_axes) return best;  // Any subset of axes still gives a lower bound.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d l = ra.col(i).cross(rb.col(j));
      const double norm = l.norm();
      if (norm > 1e-6) axis(l / norm);
    }
  }
  return best;
}

/// Lower bound of the distance of two placed parts: the largest of the bounds of the header
/// comment (oriented bounding boxes; capsule against bounding box; capsule against capsule).
double PartLowerBound(const Part& a, const Part& b) {
  const Eigen::Matrix3d ra = a.world.linear(), rb = b.world.linear();
  const Eigen::Vector3d ca = a.world * a.box_center, cb = b.world * b.box_center;
  // A sphere's box adds nothing to its exact centre-to-box bound below; next to a capsule the
  // face axes suffice (the edge axes mostly duplicate the capsule bounds).
  const bool sphere = (a.capsule && a.cap_half == 0.0) || (b.capsule && b.cap_half == 0.0);
  double best =
      sphere ? -kInf : ObbGap(ca, ra, a.box_half, cb, rb, b.box_half, !a.capsule && !b.capsule);
  Eigen::Vector3d a0, a1, b0, b1;
  if (a.capsule) {
    a0 = a.world.translation() + a.cap_half * ra.col(2);
    a1 = a.world.translation() - a.cap_half * ra.col(2);
    best = std::max(best, SegmentBoxDistance(a0, a1, cb, rb, b.box_half) - a.cap_radius);
  }
  if (b.capsule) {
    b0 = b.world.translation() + b.cap_half * rb.col(2);
    b1 = b.world.translation() - b.cap_half * rb.col(2);
    best = std::max(best, SegmentBoxDistance(b0, b1, ca, ra, a.box_half) - b.cap_radius);
  }
  if (a.capsule && b.capsule) {
    best = std::max(best, SegmentSegmentDistance(a0, a1, b0, b1) - a.cap_radius - b.cap_radius);
  }
  return best - kBoundSlackM;
}

/// Exact distance of two parts (<= 0 when touching).
double ExactDistance(const Part& a, const Part& b) {
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  const double d =
      fcl::distance(a.geometry.get(), a.world, b.geometry.get(), b.world, request, result);
  if (d <= 0.0) return d;
  // GJK can report a small positive distance for shallow contacts; confirm.
  if (d < 1e-6) {
    fcl::CollisionRequestd crequest;
    fcl::CollisionResultd cresult;
    if (fcl::collide(a.geometry.get(), a.world, b.geometry.get(), b.world, crequest, cresult) > 0) {
      return 0.0;
    }
  }
  return d;
}

void CheckFinite(const Eigen::Isometry3d& pose, const std::string& what) {
  if (!pose.matrix().allFinite()) throw CollisionSceneError(what + ": pose is not finite");
}

/// FCL geometry and bounds of one shape; `origin` is the shape's pose in the driving frame.
Part MakePart(const Geometry& g, const Eigen::Isometry3d& origin, const std::string& what) {
  CheckFinite(origin, what);
  Part part;
  part.local = origin;
  switch (g.kind) {
    case Geometry::Kind::kBox: {
      if (!(g.box_size.array() > 0.0).all() || !g.box_size.allFinite()) {
        throw CollisionSceneError(
            what + ": box sizes must be positive, got [" + std::to_string(g.box_size.x()) + ", " +
            std::to_string(g.box_size.y()) + ", " + std::to_string(g.box_size.z()) + "]");
      }
      part.geometry = std::make_shared<fcl::Boxd>(g.box_size.x(), g.box_size.y(), g.box_size.z());
      part.box_half = g.box_size / 2.0;
      break;
    }
    case Geometry::Kind::kCylinder: {
      if (!(g.radius > 0.0) || !(g.length > 0.0) || !std::isfinite(g.radius + g.length)) {
        throw CollisionSceneError(what + ": cylinder radius and length must be positive");
      }
      part.geometry = std::make_shared<fcl::Cylinderd>(g.radius, g.length);
      part.box_half = Eigen::Vector3d(g.radius, g.radius, g.length / 2.0);
      part.capsule = true;
      part.cap_half = g.length / 2.0;
      part.cap_radius = g.radius;
      break;
    }
    case Geometry::Kind::kSphere: {
      if (!(g.radius > 0.0) || !std::isfinite(g.radius)) {
        throw CollisionSceneError(what + ": sphere radius must be positive");
      }
      part.geometry = std::make_shared<fcl::Sphered>(g.radius);
      part.box_half = Eigen::Vector3d::Constant(g.radius);
      part.capsule = true;
      part.cap_radius = g.radius;
      break;
    }
    case Geometry::Kind::kMesh: {
      if (!g.mesh || g.mesh->vertices.empty() || g.mesh->triangles.empty()) {
        throw CollisionSceneError(what + ": mesh is missing or has no triangles");
      }
      const TriangleMesh& mesh = *g.mesh;
      const int n = static_cast<int>(mesh.vertices.size());
      std::vector<fcl::Triangle> triangles;
      triangles.reserve(mesh.triangles.size());
      for (const auto& t : mesh.triangles) {
        for (int v : t) {
          if (v < 0 || v >= n) {
            throw CollisionSceneError(what + ": mesh '" + mesh.source +
                                      "' has a triangle index out of range");
          }
        }
        triangles.emplace_back(t[0], t[1], t[2]);
      }
      auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      model->beginModel(static_cast<int>(triangles.size()), n);
      model->addSubModel(mesh.vertices, triangles);
      model->endModel();
      model->computeLocalAABB();
      Eigen::Vector3d lo = mesh.vertices.front(), hi = mesh.vertices.front();
      double radius = 0.0;
      for (const auto& v : mesh.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
        radius = std::max(radius, (origin * v).norm());
      }
      part.geometry = model;
      part.box_center = (lo + hi) / 2.0;
      part.box_half = (hi - lo) / 2.0;
      part.radius = radius;
      return part;
    }
  }
  part.radius = (origin * part.box_center).norm() + part.box_half.norm();
  return part;
}

/// A static obstacle: one part placed in the world, its FCL object giving the AABB.
Body MakeObstacle(const std::string& id, const Geometry& shape) {
  Body body;
  body.name = id;
  body.kind = BodyKind::kObstacle;
  body.source = shape;
  body.parts.push_back(MakePart(shape, shape.origin, "obstacle '" + id + "'"));
  const Part& part = body.parts.back();
  // fcl::CollisionObject wants a mutable geometry; it only computes its local AABB here.
  body.object = std::make_shared<fcl::CollisionObjectd>(
      std::const_pointer_cast<fcl::CollisionGeometryd>(part.geometry), shape.origin);
  body.object->computeAABB();
  part.Place(Eigen::Isometry3d::Identity());
  // Both boxes contain the shape, so does their intersection.
  part.lo = body.object->getAABB().min_.cwiseMax(part.lo);
  part.hi = body.object->getAABB().max_.cwiseMin(part.hi);
  body.UpdateBox();
  return body;
}

/// Order-independent name pair.
std::pair<std::string, std::string> NamePair(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void Bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  void Double(double v) {
    const auto bits = std::bit_cast<std::uint64_t>(v == 0.0 ? 0.0 : v);  // -0 == +0
    Bytes(&bits, sizeof bits);
  }
  void Int(std::int64_t v) { Bytes(&v, sizeof v); }
  void String(const std::string& s) {
    Int(static_cast<std::int64_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  void Pose(const Eigen::Isometry3d& p) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) Double(p.matrix()(r, c));
    }
  }
  void Shape(const Geometry& g) {
    Int(static_cast<int>(g.kind));
    Pose(g.origin);
    switch (g.kind) {
      case Geometry::Kind::kBox:
        for (int i = 0; i < 3; ++i) Double(g.box_size[i]);
        break;
      case Geometry::Kind::kCylinder:
        Double(g.radius);
        Double(g.length);
        break;
      case Geometry::Kind::kSphere:
        Double(g.radius);
        break;
      case Geometry::Kind::kMesh:
        Int(static_cast<std::int64_t>(g.mesh->vertices.size()));
        for (const auto& v : g.mesh->vertices) {
          for (int i = 0; i < 3; ++i) Double(v[i]);
        }
        for (const auto& t : g.mesh->triangles) {
          for (int i : t) Int(i);
        }
        break;
    }
  }
};

}  // namespace

struct CollisionScene::Impl {
  std::shared_ptr<const RobotModel> robot;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  CollisionSceneOptions options;
  std::vector<Body> robot_bodies;  ///< Links, then tool, then the held object (if any).
  std::vector<Body> obstacles;
  std::set<std::pair<std::string, std::string>> default_allowed;
  std::set<std::pair<std::string, std::string>> user_allowed;
  std::set<std::string> tables;  ///< Obstacle ids added by AddTable.
  std::set<int> tool_group;      ///< Links rigidly fixed to the tool link (the gripper).
  // Check lists, rebuilt on every change.
  std::vector<std::pair<int, int>> obstacle_pairs;  ///< (robot body, obstacle).
  std::vector<std::pair<int, int>> self_pairs;      ///< (robot body, robot body).
  /// Per self pair and dof: bound on the pair's relative speed (see PairReach).
  std::vector<std::vector<double>> self_reach;
  // Scratch.
  std::vector<FkJoint> fk;
  mutable std::vector<Eigen::Matrix3d> link_rotation;
  mutable std::vector<Eigen::Vector3d> link_translation;
  mutable fcl::CollisionRequestd bool_request;
  mutable fcl::CollisionResultd bool_result;
  mutable std::vector<double> motion_bound;
  mutable std::vector<double> self_bound;

  int held_index() const {
    return !robot_bodies.empty() && robot_bodies.back().kind == BodyKind::kHeld
               ? static_cast<int>(robot_bodies.size()) - 1
               : -1;
  }

  /// R_bj for a body driven by `link` whose geometry reaches `radius` from the link origin.
  std::vector<double> Reach(int link, double radius) const {
    const auto& links = robot->links();
    const auto& joints = robot->joints();
    std::vector<double> reach(static_cast<std::size_t>(robot->dof()), 0.0);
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

  Body MakeRobotBody(const std::string& name, BodyKind kind, int link,
                     const std::vector<std::pair<Geometry, Eigen::Isometry3d>>& shapes) const {
    Body body;
    body.name = name;
    body.kind = kind;
    body.link = link;
    double radius = 0.0;
    for (const auto& [g, origin] : shapes) {
      body.parts.push_back(MakePart(g, origin, "body '" + name + "'"));
      radius = std::max(radius, body.parts.back().radius);
    }
    body.reach = Reach(link, radius);
    body.moves = std::any_of(body.reach.begin(), body.reach.end(), [](double r) { return r > 0; });
    return body;
  }

  void BuildRobot() {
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
    for (const auto& [a, b] : robot->AdjacentLinkPairs()) {
      const std::string& na = links[static_cast<std::size_t>(a)].name;
      const std::string& nb = links[static_cast<std::size_t>(b)].name;
      default_allowed.insert(NamePair(na, nb));
      if (a == tool_link) default_allowed.insert(NamePair(kToolBody, nb));
      if (b == tool_link) default_allowed.insert(NamePair(kToolBody, na));
    }
    if (tool_link >= 0) {
      default_allowed.insert(NamePair(kToolBody, links[static_cast<std::size_t>(tool_link)].name));
    }
    link_rotation.assign(links.size(), Eigen::Matrix3d::Identity());
    link_translation.assign(links.size(), Eigen::Vector3d::Zero());
    for (const Joint& j : robot->joints()) {
      FkJoint f;
      f.parent = j.parent_link;
      f.child = j.child_link;
      f.dof = j.dof_index;
      f.type = j.type;
      f.rotation = j.origin.linear();
      f.rotation_identity = f.rotation.isApprox(Eigen::Matrix3d::Identity(), 0.0);
      f.translation = j.origin.translation();
      f.axis = j.axis;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(j.axis[k]) == 1.0) {
          f.coordinate_axis = k;
          f.sign = j.axis[k];
        }
      }
      fk.push_back(f);
    }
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

  bool NameTaken(const std::string& name) const {
    for (const Body& b : robot_bodies) {
      if (b.name == name) return true;
    }
    for (const Body& b : obstacles) {
      if (b.name == name) return true;
    }
    return false;
  }

  int FindObstacle(const std::string& id) const {
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      if (obstacles[i].name == id) return static_cast<int>(i);
    }
    return -1;
  }

  int RequireObstacle(const std::string& id) const {
    const int i = FindObstacle(id);
    if (i < 0) {
      std::string known;
      for (const Body& b : obstacles) known += (known.empty() ? "" : ", ") + b.name;
      throw CollisionSceneError("unknown obstacle '" + id +
                                "' (known: " + (known.empty() ? "none" : known) + ")");
    }
    return i;
  }

  bool Allowed(const Body& a, const Body& b) const {
    if (a.kind == BodyKind::kHeld || b.kind == BodyKind::kHeld) {
      const Body& held = a.kind == BodyKind::kHeld ? a : b;
      const Body& other = a.kind == BodyKind::kHeld ? b : a;
      if (other.kind == BodyKind::kTool) return true;
      if (other.kind == BodyKind::kLink && tool_group.count(other.link)) return true;
      if (std::find(held.ignored.begin(), held.ignored.end(), other.name) != held.ignored.end()) {
        return true;
      }
    }
    if (b.kind == BodyKind::kObstacle && tables.count(b.name) && !a.moves &&
        a.kind == BodyKind::kLink) {
      return true;
    }
    const auto key = NamePair(a.name, b.name);
    return default_allowed.count(key) > 0 || user_allowed.count(key) > 0;
  }

  void Rebuild() {
    obstacle_pairs.clear();
    self_pairs.clear();
    self_reach.clear();
    for (std::size_t a = 0; a < robot_bodies.size(); ++a) {
      for (std::size_t o = 0; o < obstacles.size(); ++o) {
        if (!Allowed(robot_bodies[a], obstacles[o])) {
          obstacle_pairs.emplace_back(static_cast<int>(a), static_cast<int>(o));
        }
      }
    }
    for (std::size_t a = 0; a < robot_bodies.size(); ++a) {
      for (std::size_t b = a + 1; b < robot_bodies.size(); ++b) {
        const Body& ba = robot_bodies[a];
        const Body& bb = robot_bodies[b];
        if (!ba.moves && !bb.moves) continue;  // Rigidly fixed to each other.
        if (!Allowed(ba, bb)) {
          self_pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
          self_reach.push_back(PairReach(ba, bb));
        }
      }
    }
  }

  /// Movable dofs between `link` and the root.
  std::vector<bool> AncestorDofs(int link) const {
    std::vector<bool> dofs(static_cast<std::size_t>(robot->dof()), false);
    const auto& links = robot->links();
    const auto& joints = robot->joints();
    for (int j = links[static_cast<std::size_t>(link)].parent_joint; j >= 0;) {
      const Joint& joint = joints[static_cast<std::size_t>(j)];
      if (joint.dof_index >= 0) dofs[static_cast<std::size_t>(joint.dof_index)] = true;
      j = joint.parent_link >= 0 ? links[static_cast<std::size_t>(joint.parent_link)].parent_joint
                                 : -1;
    }
    return dofs;
  }

  /// Joints above the deepest common ancestor of two robot bodies move both rigidly and keep
  /// their distance, so only the joints below it count: the pair's distance changes at most
  /// by sum_j |qdot_j| (R_aj [j moves a only] + R_bj [j moves b only]).
  std::vector<double> PairReach(const Body& a, const Body& b) const {
    const std::vector<bool> da = AncestorDofs(a.link), db = AncestorDofs(b.link);
    std::vector<double> reach(da.size(), 0.0);
    for (std::size_t j = 0; j < da.size(); ++j) {
      if (da[j] && !db[j]) reach[j] += a.reach[j];
      if (db[j] && !da[j]) reach[j] += b.reach[j];
    }
    return reach;
  }

  void CheckQ(const Eigen::VectorXd& q) const {
    if (q.size() != robot->dof()) {
      throw CollisionSceneError("joint vector has " + std::to_string(q.size()) +
                                " values, robot '" + robot->name() + "' has " +
                                std::to_string(robot->dof()) + " joints");
    }
  }

  /// Link poses in the world at q (same as base * RobotModel::ForwardKinematics).
  void Kinematics(const Eigen::VectorXd& q) const {
    link_rotation[0] = base.linear();
    link_translation[0] = base.translation();
    for (const FkJoint& j : fk) {
      const Eigen::Matrix3d& rp = link_rotation[static_cast<std::size_t>(j.parent)];
      Eigen::Matrix3d& r = link_rotation[static_cast<std::size_t>(j.child)];
      Eigen::Vector3d& t = link_translation[static_cast<std::size_t>(j.child)];
      t = link_translation[static_cast<std::size_t>(j.parent)] + rp * j.translation;
      if (j.rotation_identity) {
        r = rp;
      } else {
        r.noalias() = rp * j.rotation;
      }
      if (j.type == JointType::kFixed) continue;
      const double v = q[j.dof];
      if (j.type == JointType::kPrismatic) {
        t += r * (j.axis * v);
        continue;
      }
      if (j.coordinate_axis < 0) {
        const Eigen::Matrix3d rot = Eigen::AngleAxisd(v, j.axis).toRotationMatrix();
        r = Eigen::Matrix3d(r * rot);
        continue;
      }
      const double c = std::cos(v), s = j.sign * std::sin(v);
      const int k1 = (j.coordinate_axis + 1) % 3, k2 = (j.coordinate_axis + 2) % 3;
      // R * Rot_k(angle): columns k1, k2 rotate in their plane.
      const Eigen::Vector3d a = r.col(k1), b = r.col(k2);
      r.col(k1) = c * a + s * b;
      r.col(k2) = c * b - s * a;
    }
  }

  void Update(const Eigen::VectorXd& q) const {
    Kinematics(q);
    for (const Body& b : robot_bodies) {
      const Eigen::Matrix3d& r = link_rotation[static_cast<std::size_t>(b.link)];
      const Eigen::Vector3d& t = link_translation[static_cast<std::size_t>(b.link)];
      for (const Part& p : b.parts) {
        p.world.linear().noalias() = r * p.local.linear();
        p.world.translation().noalias() = r * p.local.translation();
        p.world.translation() += t;
        const Eigen::Vector3d c = p.world * p.box_center;
        const Eigen::Vector3d h = p.world.linear().cwiseAbs() * p.box_half;
        p.lo = c - h;
        p.hi = c + h;
      }
      b.UpdateBox();
    }
  }

  bool Collide(const Part& a, const Part& b) const {
    if (!BoxesOverlap(a, b)) return false;
    bool_result.clear();
    return fcl::collide(a.geometry.get(), a.world, b.geometry.get(), b.world, bool_request,
                        bool_result) > 0;
  }

  bool CollideBodies(const Body& a, const Body& b) const {
    if (!BoxesOverlap(a, b)) return false;
    for (const Part& pa : a.parts) {
      for (const Part& pb : b.parts) {
        if (Collide(pa, pb)) return true;
      }
    }
    return false;
  }

  static CollisionReport Contact(const Body& a, const Body& b) {
    CollisionReport report;
    for (const Part& pa : a.parts) {
      for (const Part& pb : b.parts) {
        if (!BoxesOverlap(pa, pb)) continue;
        fcl::CollisionRequestd request(1, true);
        fcl::CollisionResultd result;
        if (fcl::collide(pa.geometry.get(), pa.world, pb.geometry.get(), pb.world, request,
                         result) == 0) {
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
    return report;
  }

  static double Distance(const Part& a, const Part& b) { return ExactDistance(a, b); }

  /// Lower bound of the distance of two bodies: box gaps for far parts, the analytic bound
  /// (PartLowerBound) for near ones, and the exact FCL distance where that bound is below
  /// the resolution (so a pair is reported closer than it only on an exact distance).
  double ClearanceBound(const Body& a, const Body& b) const {
    const double body_gap = BoxGap(a, b);
    if (body_gap > kExactDistanceBelowM) return body_gap;
    const double eps = options.motion_clearance_m;
    double best = kInf;
    for (const Part& pa : a.parts) {
      for (const Part& pb : b.parts) {
        const double gap = BoxGap(pa, pb);
        double d = gap > kExactDistanceBelowM ? gap : std::max(gap, PartLowerBound(pa, pb));
        if (d < eps) d = Distance(pa, pb);
        best = std::min(best, d);
        if (best <= 0.0) return best;
      }
    }
    return best;
  }

  bool AnyCollision() const {
    for (const auto& [a, o] : obstacle_pairs) {
      if (CollideBodies(robot_bodies[static_cast<std::size_t>(a)],
                        obstacles[static_cast<std::size_t>(o)])) {
        return true;
      }
    }
    for (const auto& [a, b] : self_pairs) {
      if (CollideBodies(robot_bodies[static_cast<std::size_t>(a)],
                        robot_bodies[static_cast<std::size_t>(b)])) {
        return true;
      }
    }
    return false;
  }

  template <typename Fn>
  void ForEachPair(Fn&& fn) const {
    for (const auto& [a, o] : obstacle_pairs) {
      if (!fn(robot_bodies[static_cast<std::size_t>(a)], obstacles[static_cast<std::size_t>(o)], a,
              -1)) {
        return;
      }
    }
    for (std::size_t k = 0; k < self_pairs.size(); ++k) {
      const auto& [a, b] = self_pairs[k];
      if (!fn(robot_bodies[static_cast<std::size_t>(a)], robot_bodies[static_cast<std::size_t>(b)],
              -1, static_cast<int>(k))) {
        return;
      }
    }
  }

  /// Continuous check of one segment; `report` gets fraction, bodies, clearance, samples.
  void Motion(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, MotionReport* report) const {
    const Eigen::VectorXd dq = q1 - q0;
    motion_bound.assign(robot_bodies.size(), 0.0);
    for (std::size_t b = 0; b < robot_bodies.size(); ++b) {
      double d = 0.0;
      for (Eigen::Index j = 0; j < dq.size(); ++j) {
        d += std::abs(dq[j]) * robot_bodies[b].reach[static_cast<std::size_t>(j)];
      }
      motion_bound[b] = d;
    }
    self_bound.assign(self_pairs.size(), 0.0);
    for (std::size_t k = 0; k < self_pairs.size(); ++k) {
      double d = 0.0;
      for (Eigen::Index j = 0; j < dq.size(); ++j) {
        d += std::abs(dq[j]) * self_reach[k][static_cast<std::size_t>(j)];
      }
      self_bound[k] = d;
    }
    const double eps = options.motion_clearance_m;
    double s = 0.0, last_free = 0.0;
    Eigen::VectorXd q(q0.size());
    for (int samples = 1;; ++samples) {
      if (s >= 1.0) {
        q = q1;
      } else {
        q = q0 + s * dq;
      }
      Update(q);
      // Pass 1: a cheap lower bound (box gaps) per pair; exact distances where it is below
      // the resolution. Pairs that do not move relative to each other (bound 0) keep their
      // distance, so they are checked at the first sample only.
      candidates.clear();
      bool hit = false;
      ForEachPair([&](const Body& a, const Body& b, int ia, int ib) {
        // ia >= 0: robot body ia against an obstacle; else self pair ib.
        const double rate = ia >= 0 ? motion_bound[static_cast<std::size_t>(ia)]
                                    : self_bound[static_cast<std::size_t>(ib)];
        if (rate == 0.0 && samples > 1) return true;
        double d = PartGap(a, b);
        bool exact = false;
        if (d < eps) {
          d = ClearanceBound(a, b);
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
        best->step = std::max(best->step, ClearanceBound(*best->a, *best->b) / best->rate);
        best->exact = true;
      }
      last_free = s;
      s = std::min(1.0, s + step);
    }
  }

  static void Hit(const Body& a, const Body& b, double d, double s, double last_free,
                  MotionReport* report) {
    report->collision = true;
    report->fraction = std::min(s, 1.0);
    report->last_free_fraction = last_free;
    report->body_a = a.name;
    report->body_b = b.name;
    report->clearance_m = d;
  }

  /// Smallest gap between the parts' boxes: a lower bound of the bodies' distance.
  static double PartGap(const Body& a, const Body& b) {
    const double body_gap = BoxGap(a, b);
    if (body_gap > 0.0) return body_gap;
    double best = kInf;
    for (const Part& pa : a.parts) {
      for (const Part& pb : b.parts) best = std::min(best, BoxGap(pa, pb));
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
  mutable std::vector<Candidate> candidates;
};

Geometry BoxShape(const Eigen::Vector3d& size_m, const Eigen::Isometry3d& pose) {
  Geometry g;
  g.kind = Geometry::Kind::kBox;
  g.box_size = size_m;
  g.origin = pose;
  return g;
}

Geometry CylinderShape(double radius_m, double length_m, const Eigen::Isometry3d& pose) {
  Geometry g;
  g.kind = Geometry::Kind::kCylinder;
  g.radius = radius_m;
  g.length = length_m;
  g.origin = pose;
  return g;
}

Geometry SphereShape(double radius_m, const Eigen::Isometry3d& pose) {
  Geometry g;
  g.kind = Geometry::Kind::kSphere;
  g.radius = radius_m;
  g.origin = pose;
  return g;
}

double ShapeDistanceLowerBound(const Geometry& a, const Geometry& b) {
  const Part pa = MakePart(a, a.origin, "shape a"), pb = MakePart(b, b.origin, "shape b");
  pa.Place(Eigen::Isometry3d::Identity());
  pb.Place(Eigen::Isometry3d::Identity());
  return PartLowerBound(pa, pb);
}

double ShapeDistance(const Geometry& a, const Geometry& b) {
  const Part pa = MakePart(a, a.origin, "shape a"), pb = MakePart(b, b.origin, "shape b");
  pa.Place(Eigen::Isometry3d::Identity());
  pb.Place(Eigen::Isometry3d::Identity());
  return ExactDistance(pa, pb);
}

Geometry MeshShape(std::shared_ptr<const TriangleMesh> mesh, const Eigen::Isometry3d& pose) {
  Geometry g;
  g.kind = Geometry::Kind::kMesh;
  g.mesh = std::move(mesh);
  g.origin = pose;
  return g;
}

CollisionScene::CollisionScene(std::shared_ptr<const RobotModel> robot,
                               const Eigen::Isometry3d& base_pose, CollisionSceneOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (!robot) throw CollisionSceneError("CollisionScene needs a robot model");
  if (!(options.motion_clearance_m > 0.0) || !std::isfinite(options.motion_clearance_m)) {
    throw CollisionSceneError("motion_clearance_m must be positive, got " +
                              std::to_string(options.motion_clearance_m));
  }
  CheckFinite(base_pose, "robot base");
  impl_->robot = std::move(robot);
  impl_->base = base_pose;
  impl_->options = options;
  impl_->BuildRobot();
  impl_->Rebuild();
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
  impl_->obstacles.push_back(MakeObstacle(id, shape));
  impl_->Rebuild();
}

void CollisionScene::AddTable(const std::string& id, double top_z, const Eigen::Vector3d& size_m,
                              const Eigen::Vector2d& center_xy) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(center_xy.x(), center_xy.y(), top_z - size_m.z() / 2.0);
  impl_->tables.insert(id);
  try {
    AddObstacle(id, BoxShape(size_m, pose));
  } catch (...) {
    impl_->tables.erase(id);
    throw;
  }
}

void CollisionScene::MoveObstacle(const std::string& id, const Eigen::Isometry3d& pose) {
  Body& body = impl_->obstacles[static_cast<std::size_t>(impl_->RequireObstacle(id))];
  Geometry shape = body.source;
  shape.origin = pose;
  body = MakeObstacle(id, shape);  // New geometry: copies of the scene share the old one.
}

void CollisionScene::RemoveObstacle(const std::string& id) {
  impl_->obstacles.erase(impl_->obstacles.begin() + impl_->RequireObstacle(id));
  impl_->tables.erase(id);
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
  impl_->user_allowed.insert(NamePair(a, b));
  impl_->Rebuild();
}

void CollisionScene::DisallowCollision(const std::string& a, const std::string& b) {
  impl_->user_allowed.erase(NamePair(a, b));
  impl_->Rebuild();
}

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
    return ba->kind == BodyKind::kObstacle ? impl_->Allowed(*bb, *ba) : impl_->Allowed(*ba, *bb);
  }
  const auto key = NamePair(a, b);
  return impl_->default_allowed.count(key) > 0 || impl_->user_allowed.count(key) > 0;
}

bool CollisionScene::InCollision(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  return impl_->AnyCollision();
}

CollisionReport CollisionScene::CheckState(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  CollisionReport report;
  impl_->ForEachPair([&](const Body& a, const Body& b, int, int) {
    if (!impl_->CollideBodies(a, b)) return true;
    report = Impl::Contact(a, b);
    if (!report.collision) {  // Boolean and contact queries disagree only at grazing contact.
      report.collision = true;
      report.body_a = a.name;
      report.body_b = b.name;
    }
    return false;
  });
  return report;
}

std::vector<CollisionReport> CollisionScene::AllContacts(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  std::vector<CollisionReport> reports;
  impl_->ForEachPair([&](const Body& a, const Body& b, int, int) {
    if (impl_->CollideBodies(a, b)) {
      CollisionReport r = Impl::Contact(a, b);
      r.collision = true;
      r.body_a = a.name;
      r.body_b = b.name;
      reports.push_back(r);
    }
    return true;
  });
  return reports;
}

ClearanceReport CollisionScene::Clearance(const Eigen::VectorXd& q) const {
  impl_->CheckQ(q);
  impl_->Update(q);
  ClearanceReport report;
  report.distance_m = kInf;
  impl_->ForEachPair([&](const Body& a, const Body& b, int, int) {
    for (const Part& pa : a.parts) {
      for (const Part& pb : b.parts) {
        const double d = Impl::Distance(pa, pb);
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

MotionReport CollisionScene::CheckMotion(const Eigen::VectorXd& q0,
                                         const Eigen::VectorXd& q1) const {
  impl_->CheckQ(q0);
  impl_->CheckQ(q1);
  MotionReport report;
  impl_->Motion(q0, q1, &report);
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
    impl_->Motion(path[i], path[i + 1], &segment);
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
  double best = 0.0;
  for (const Body& b : impl_->robot_bodies) {
    double d = 0.0;
    for (Eigen::Index j = 0; j < q0.size(); ++j) {
      d += std::abs(q1[j] - q0[j]) * b.reach[static_cast<std::size_t>(j)];
    }
    best = std::max(best, d);
  }
  return best;
}

std::uint64_t CollisionScene::GeometryHash() const {
  Hasher h;
  const RobotModel& robot = *impl_->robot;
  h.String(robot.name());
  h.Int(robot.dof());
  for (const Body& b : impl_->robot_bodies) {
    if (b.kind == BodyKind::kHeld) continue;
    h.String(b.name);
    for (const Part& p : b.parts) {
      h.Pose(p.local);
      for (int i = 0; i < 3; ++i) h.Double(p.box_half[i]);
    }
  }
  for (const Joint& j : robot.joints()) {
    h.Pose(j.origin);
    for (int i = 0; i < 3; ++i) h.Double(j.axis[i]);
    h.Double(j.lower);
    h.Double(j.upper);
    h.Int(static_cast<int>(j.type));
  }
  h.Pose(robot.tool().tcp);
  h.Pose(impl_->base);
  h.Double(impl_->options.motion_clearance_m);
  std::map<std::string, const Body*> sorted;
  for (const Body& b : impl_->obstacles) sorted[b.name] = &b;
  for (const auto& [id, b] : sorted) {
    h.String(id);
    h.Int(impl_->tables.count(id) ? 1 : 0);
    h.Shape(b->source);
  }
  if (const int held = impl_->held_index(); held >= 0) {
    const Body& b = impl_->robot_bodies[static_cast<std::size_t>(held)];
    h.String("held:" + b.name);
    h.Shape(b.source);
    std::vector<std::string> ignored = b.ignored;
    std::sort(ignored.begin(), ignored.end());
    for (const auto& n : ignored) h.String(n);
  }
  for (const auto& [a, b] : impl_->user_allowed) {
    h.String(a);
    h.String(b);
  }
  return h.h;
}

}  // namespace robosched::planning
