#include "shape_bounds.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <utility>
#include <vector>

namespace robosched::planning {
namespace collision {
namespace {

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

}  // namespace

/// Lower bound of the distance of two placed parts: the largest of the bounds of
/// docs/planning.md (oriented bounding boxes; capsule against bounding box; capsule against
/// capsule).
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

bool PartsApart(const Part& a, const Part& b, double gap) {
  const double need = gap + kBoundSlackM;
  const Eigen::Matrix3d ra = a.world.linear(), rb = b.world.linear();
  Eigen::Vector3d a0, a1, b0, b1;
  if (a.capsule) {
    a0 = a.world.translation() + a.cap_half * ra.col(2);
    a1 = a.world.translation() - a.cap_half * ra.col(2);
  }
  if (b.capsule) {
    b0 = b.world.translation() + b.cap_half * rb.col(2);
    b1 = b.world.translation() - b.cap_half * rb.col(2);
  }
  if (a.capsule && b.capsule &&
      SegmentSegmentDistance(a0, a1, b0, b1) - a.cap_radius - b.cap_radius > need) {
    return true;
  }
  const Eigen::Vector3d ca = a.world * a.box_center, cb = b.world * b.box_center;
  const bool sphere = (a.capsule && a.cap_half == 0.0) || (b.capsule && b.cap_half == 0.0);
  if (!sphere && ObbGap(ca, ra, a.box_half, cb, rb, b.box_half, false) > need) return true;
  if (a.capsule && SegmentBoxDistance(a0, a1, cb, rb, b.box_half) - a.cap_radius > need) {
    return true;
  }
  if (b.capsule && SegmentBoxDistance(b0, b1, ca, ra, a.box_half) - b.cap_radius > need) {
    return true;
  }
  return !sphere && !a.capsule && !b.capsule &&
         ObbGap(ca, ra, a.box_half, cb, rb, b.box_half, true) > need;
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

}  // namespace collision

using collision::ExactDistance;
using collision::MakePart;
using collision::Part;
using collision::PartLowerBound;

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

Geometry MeshShape(std::shared_ptr<const TriangleMesh> mesh, const Eigen::Isometry3d& pose) {
  Geometry g;
  g.kind = Geometry::Kind::kMesh;
  g.mesh = std::move(mesh);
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

}  // namespace robosched::planning
