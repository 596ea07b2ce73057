#include "scene_hash.hpp"

#include <algorithm>
#include <bit>
#include <map>
#include <string>
#include <vector>

#include "collision_world.hpp"

namespace robosched::planning::collision {
namespace {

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

std::uint64_t SceneHash(const CollisionWorld& world) {
  Hasher h;
  const RobotModel& robot = *world.robot;
  h.String(robot.name());
  h.Int(robot.dof());
  for (const Body& b : world.robot_bodies) {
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
  h.Pose(world.base);
  h.Double(world.options.motion_clearance_m);
  std::map<std::string, const Body*> sorted;
  for (const Body& b : world.obstacles) sorted[b.name] = &b;
  for (const auto& [id, b] : sorted) {
    h.String(id);
    h.Int(world.tables.count(id) ? 1 : 0);
    h.Shape(b->source);
  }
  if (const int held = world.held_index(); held >= 0) {
    const Body& b = world.robot_bodies[static_cast<std::size_t>(held)];
    h.String("held:" + b.name);
    h.Shape(b.source);
    std::vector<std::string> ignored = b.ignored;
    std::sort(ignored.begin(), ignored.end());
    for (const auto& n : ignored) h.String(n);
  }
  for (const auto& [a, b] : world.acm.ExplicitPairs()) {
    h.String(a);
    h.String(b);
  }
  return h.h;
}

}  // namespace robosched::planning::collision
