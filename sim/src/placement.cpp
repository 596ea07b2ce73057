#include "robosched/sim/placement.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace robosched {
namespace {

[[noreturn]] void Bad(const std::string& field, const std::string& what) {
  throw std::invalid_argument(fmt::format("placement: {} {}", field, what));
}

void Positive(double v, const std::string& field) {
  if (!std::isfinite(v) || v <= 0.0)
    Bad(field, fmt::format("must be a finite number > 0 (got {})", v));
}

void CheckPose(const Pose& p, const std::string& field) {
  if (!p.position.allFinite()) Bad(field + ".position", "must be finite");
  if (!p.orientation.coeffs().allFinite()) Bad(field + ".orientation", "must be finite");
  const double n = p.orientation.norm();
  if (std::abs(n - 1.0) > 1e-6)
    Bad(field + ".orientation", fmt::format("must be a unit quaternion (norm {})", n));
}

void CheckShape(const Shape& s, const std::string& field) {
  switch (s.kind) {
    case ShapeKind::kBox:
      Positive(s.box_extents_m.x(), field + ".box_extents_m.x");
      Positive(s.box_extents_m.y(), field + ".box_extents_m.y");
      Positive(s.box_extents_m.z(), field + ".box_extents_m.z");
      return;
    case ShapeKind::kCylinder:
      Positive(s.radius_m, field + ".radius_m");
      Positive(s.height_m, field + ".height_m");
      return;
    case ShapeKind::kSphere:
      Positive(s.radius_m, field + ".radius_m");
      return;
    case ShapeKind::kConvexMesh: {
      const auto& v = s.vertices_m;
      if (v.size() < 4)
        Bad(field + ".vertices_m", fmt::format("needs at least 4 vertices (got {})", v.size()));
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].allFinite()) Bad(fmt::format("{}.vertices_m[{}]", field, i), "must be finite");
      }
      // Not all in one plane: the farthest point from v0, then from the line, then the plane.
      std::size_t a = 0;
      for (std::size_t i = 1; i < v.size(); ++i) {
        if ((v[i] - v[0]).squaredNorm() > (v[a] - v[0]).squaredNorm()) a = i;
      }
      const Eigen::Vector3d d = v[a] - v[0];
      std::size_t b = 0;
      double best = 0.0;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const double c = d.cross(v[i] - v[0]).squaredNorm();
        if (c > best) best = c, b = i;
      }
      const Eigen::Vector3d n = d.cross(v[b] - v[0]);
      double height = 0.0;
      for (const auto& p : v) height = std::max(height, std::abs(n.dot(p - v[0])));
      const double scale = d.norm();
      if (scale <= 0.0 || n.norm() <= 1e-12 * scale * scale || height <= 1e-9 * n.norm() * scale)
        Bad(field + ".vertices_m", "must span a volume (all vertices lie in one plane or line)");
      return;
    }
  }
  Bad(field + ".kind", "is not a known shape kind");
}

void CheckMaterial(const PhysicsBody& b, const std::string& field, bool needs_mass) {
  if (needs_mass) Positive(b.mass_kg, field + ".mass_kg");
  if (!std::isfinite(b.friction) || b.friction < 0.0)
    Bad(field + ".friction", fmt::format("must be a finite number >= 0 (got {})", b.friction));
  if (!std::isfinite(b.restitution) || b.restitution < 0.0 || b.restitution > 1.0)
    Bad(field + ".restitution", fmt::format("must be in [0, 1] (got {})", b.restitution));
}

void CheckBody(const PhysicsBody& b, const std::string& field, bool needs_mass, bool check_pose) {
  CheckShape(b.shape, field + ".shape");
  CheckMaterial(b, field, needs_mass);
  if (check_pose) CheckPose(b.pose, field + ".pose");
}

void CheckTable(const TableSpec& t, const std::string& field) {
  if (!t.present) return;
  if (!std::isfinite(t.top_z_m)) Bad(field + ".top_z_m", "must be finite");
  if (!t.center_xy_m.allFinite()) Bad(field + ".center_xy_m", "must be finite");
  Positive(t.size_xy_m.x(), field + ".size_xy_m.x");
  Positive(t.size_xy_m.y(), field + ".size_xy_m.y");
  Positive(t.thickness_m, field + ".thickness_m");
  if (!std::isfinite(t.friction) || t.friction < 0.0)
    Bad(field + ".friction", fmt::format("must be a finite number >= 0 (got {})", t.friction));
  if (!std::isfinite(t.restitution) || t.restitution < 0.0 || t.restitution > 1.0)
    Bad(field + ".restitution", fmt::format("must be in [0, 1] (got {})", t.restitution));
}

}  // namespace

Shape Shape::Box(const Eigen::Vector3d& extents_m) {
  Shape s;
  s.kind = ShapeKind::kBox;
  s.box_extents_m = extents_m;
  return s;
}

Shape Shape::Cylinder(double radius_m, double height_m) {
  Shape s;
  s.kind = ShapeKind::kCylinder;
  s.radius_m = radius_m;
  s.height_m = height_m;
  return s;
}

Shape Shape::Sphere(double radius_m) {
  Shape s;
  s.kind = ShapeKind::kSphere;
  s.radius_m = radius_m;
  return s;
}

Shape Shape::ConvexMesh(std::vector<Eigen::Vector3d> vertices_m) {
  Shape s;
  s.kind = ShapeKind::kConvexMesh;
  s.vertices_m = std::move(vertices_m);
  return s;
}

std::pair<double, double> ShapeZRange(const Shape& shape, const Pose& pose) {
  const Eigen::Matrix3d r = pose.orientation.toRotationMatrix();
  const double z = pose.position.z();
  double half = 0.0;
  switch (shape.kind) {
    case ShapeKind::kBox:
      half = 0.5 * (std::abs(r(2, 0)) * shape.box_extents_m.x() +
                    std::abs(r(2, 1)) * shape.box_extents_m.y() +
                    std::abs(r(2, 2)) * shape.box_extents_m.z());
      break;
    case ShapeKind::kCylinder: {
      const double az = std::min(1.0, std::abs(r(2, 2)));
      half = az * 0.5 * shape.height_m + shape.radius_m * std::sqrt(1.0 - az * az);
      break;
    }
    case ShapeKind::kSphere:
      half = shape.radius_m;
      break;
    case ShapeKind::kConvexMesh: {
      if (shape.vertices_m.empty()) return {z, z};
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& v : shape.vertices_m) {
        const double vz = r.row(2).dot(v);
        lo = std::min(lo, vz);
        hi = std::max(hi, vz);
      }
      return {z + lo, z + hi};
    }
  }
  return {z - half, z + half};
}

const char* ToString(PlacementOutcome outcome) {
  switch (outcome) {
    case PlacementOutcome::kStable:
      return "stable";
    case PlacementOutcome::kToppled:
      return "toppled";
    case PlacementOutcome::kSlid:
      return "slid";
    case PlacementOutcome::kFellOff:
      return "fell_off";
    case PlacementOutcome::kNotSettled:
      return "not_settled";
  }
  return "unknown";
}

PlacementResult PlacementModel::Settle(const PlacementRequest& request) const {
  CheckBody(request.object, "object", /*needs_mass=*/true, /*check_pose=*/true);
  CheckPose(request.target, "target");
  CheckTable(request.table, "table");
  for (std::size_t i = 0; i < request.world.size(); ++i) {
    const PhysicsBody& b = request.world[i];
    CheckBody(b, fmt::format("world[{}] ('{}')", i, b.id), b.dynamic, /*check_pose=*/true);
  }
  return DoSettle(request);
}

PlacementResult KeepPlacementModel::DoSettle(const PlacementRequest& request) const {
  PlacementResult r;
  r.settled = request.object.pose;
  r.world_poses.reserve(request.world.size());
  for (const auto& b : request.world) r.world_poses.push_back(b.pose);
  return r;
}

std::string BulletPlacementOptions::Validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(time_step_s)) return "time_step_s must be > 0";
  if (!positive(time_limit_s)) return "time_limit_s must be > 0";
  if (time_limit_s / time_step_s > 1e7) return "time_limit_s / time_step_s must be <= 1e7 steps";
  if (solver_iterations < 1) return "solver_iterations must be >= 1";
  if (!positive(collision_margin_m)) return "collision_margin_m must be > 0";
  if (!non_negative(sleep_linear_m_per_s)) return "sleep_linear_m_per_s must be >= 0";
  if (!non_negative(sleep_angular_rad_per_s)) return "sleep_angular_rad_per_s must be >= 0";
  if (!non_negative(sleep_time_s)) return "sleep_time_s must be >= 0";
  if (!non_negative(max_tilt_rad)) return "max_tilt_rad must be >= 0";
  if (!non_negative(max_slide_m)) return "max_slide_m must be >= 0";
  if (!non_negative(max_drop_m)) return "max_drop_m must be >= 0";
  if (!non_negative(below_table_m)) return "below_table_m must be >= 0";
  return {};
}

DeployChoice ChooseDeploySlot(const PlacementModel& model, const DeployRequest& request) {
  CheckBody(request.object, "object", /*needs_mass=*/true, /*check_pose=*/false);
  CheckTable(request.table, "table");
  if (!std::isfinite(request.release_height_m) || request.release_height_m < 0.0)
    Bad("release_height_m",
        fmt::format("must be a finite number >= 0 (got {})", request.release_height_m));
  for (std::size_t i = 0; i < request.world.size(); ++i) {
    const PhysicsBody& b = request.world[i];
    CheckBody(b, fmt::format("world[{}] ('{}')", i, b.id), b.dynamic, /*check_pose=*/true);
  }
  std::vector<PhysicsBody> occupants;
  for (std::size_t i = 0; i < request.slots.size(); ++i) {
    const DeploySlot& s = request.slots[i];
    const std::string f = fmt::format("slots[{}]", i);
    CheckPose(s.pose, f + ".pose");
    if (s.max_stack < 1) Bad(f + ".max_stack", fmt::format("must be >= 1 (got {})", s.max_stack));
    if (s.surface_z_m && !std::isfinite(*s.surface_z_m)) Bad(f + ".surface_z_m", "must be finite");
    for (std::size_t j = 0; j < s.occupants.size(); ++j) {
      const PhysicsBody& b = s.occupants[j];
      CheckBody(b, fmt::format("{}.occupants[{}] ('{}')", f, j, b.id), b.dynamic, true);
      occupants.push_back(b);
    }
  }

  PlacementRequest place;
  place.object = request.object;
  place.table = request.table;
  place.world = request.world;
  place.world.insert(place.world.end(), occupants.begin(), occupants.end());

  DeployChoice choice;
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < request.slots.size(); ++i) {
    const DeploySlot& s = request.slots[i];
    const int level = static_cast<int>(s.occupants.size());
    if (level >= s.max_stack) {
      notes.push_back(fmt::format("slot {} full ({}/{})", i, level, s.max_stack));
      continue;
    }
    Pose target = s.pose;
    // Offset from the object's frame down to its lowest point in the slot's orientation.
    const double bottom =
        ShapeZRange(request.object.shape, Pose{Eigen::Vector3d::Zero(), s.pose.orientation}).first;
    if (level > 0) {
      const PhysicsBody& top = s.occupants.back();
      target.position.z() = ShapeZRange(top.shape, top.pose).second - bottom;
    } else if (s.surface_z_m) {
      target.position.z() = *s.surface_z_m - bottom;
    }
    place.target = target;
    place.object.pose = target;
    place.object.pose.position.z() += request.release_height_m;
    PlacementResult r = model.Settle(place);
    if (r.stable()) {
      choice.found = true;
      choice.slot = static_cast<int>(i);
      choice.level = level;
      choice.target = target;
      choice.placement = std::move(r);
      return choice;
    }
    notes.push_back(
        fmt::format("slot {} level {} {}: {}", i, level, ToString(r.outcome), r.reason));
  }
  choice.reason = "no stable slot";
  if (request.slots.empty()) choice.reason += ": no slots";
  for (std::size_t i = 0; i < notes.size(); ++i) choice.reason += (i == 0 ? ": " : "; ") + notes[i];
  return choice;
}

}  // namespace robosched
