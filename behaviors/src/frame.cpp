#include "robosched/behaviors/frame.hpp"

#include <cmath>
#include <utility>

#include "robosched/behaviors/learning/generalization.hpp"

namespace robosched {

Frame Frame::FromPose(const Pose& pose) {
  Frame f;
  f.origin = pose.position;
  f.rotation = pose.orientation.normalized();
  f.axes = f.rotation.toRotationMatrix();
  return f;
}

Pose Frame::ToFrame(const Pose& world) const {
  Pose local;
  local.position = axes.inverse() * (world.position - origin);
  local.orientation = (rotation.conjugate() * world.orientation).normalized();
  return local;
}

Pose Frame::ToWorld(const Pose& local) const {
  Pose world;
  world.position = origin + axes * local.position;
  world.orientation = (rotation * local.orientation).normalized();
  return world;
}

namespace {

/// y and z completing the unit x axis to a right-handed frame: z the unit vector orthogonal to
/// x with the smallest angle to `up`; when x is parallel to `up`, the world x axis (or y)
/// projected orthogonal to x.
std::pair<Eigen::Vector3d, Eigen::Vector3d> CompleteAxes(const Eigen::Vector3d& x_unit,
                                                         const Eigen::Vector3d& up) {
  const Eigen::Vector3d up_unit = up.normalized();
  Eigen::Vector3d z = up_unit - up_unit.dot(x_unit) * x_unit;
  if (z.norm() < 1e-9) {
    Eigen::Vector3d ref = std::abs(x_unit.dot(Eigen::Vector3d::UnitX())) < 0.9
                              ? Eigen::Vector3d::UnitX()
                              : Eigen::Vector3d::UnitY();
    z = ref - ref.dot(x_unit) * x_unit;
  }
  z.normalize();
  return {z.cross(x_unit), z};
}

/// The frame with origin `origin` and axes (x, y, z), y and z completing x / |x| (CompleteAxes);
/// its rotation part is that of the unit axes.
Frame AxisFrame(const Eigen::Vector3d& origin, const Eigen::Vector3d& x,
                const Eigen::Vector3d& up) {
  const Eigen::Vector3d x_unit = x.normalized();
  const auto [y, z] = CompleteAxes(x_unit, up);
  Eigen::Matrix3d r;
  r.col(0) = x_unit;
  r.col(1) = y;
  r.col(2) = z;
  Frame f;
  f.origin = origin;
  f.rotation = Eigen::Quaterniond(r).normalized();
  f.axes = r;
  f.axes.col(0) = x;
  return f;
}

}  // namespace

Frame TransferFrame(const Eigen::Vector3d& o_p, double d_p, const Eigen::Vector3d& o_s, double d_s,
                    const Eigen::Vector3d& up) {
  constexpr double kMinLength = 1e-6;
  Eigen::Vector3d dir = o_s - o_p;
  const double dist = dir.norm();
  dir = dist > 0.0 ? Eigen::Vector3d(dir / dist) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d p_cut_p = o_p + d_p * dir;
  const Eigen::Vector3d p_cut_s = o_s - d_s * dir;
  Eigen::Vector3d x = p_cut_s - p_cut_p;
  if (x.dot(dir) < kMinLength) x = kMinLength * dir;  // overlapping hulls
  return AxisFrame(p_cut_p, x, up);
}

Frame ProgressFrame(const Eigen::Vector3d& exit, const Eigen::Vector3d& entry,
                    const Eigen::Vector3d& fallback, const Eigen::Vector3d& up) {
  Eigen::Vector3d x = entry - exit;
  if (x.norm() < 1e-9) {
    x = fallback;
    if (std::abs(x.x()) + std::abs(x.y()) > 1e-9) x.z() = 0.0;
    if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  }
  Frame f = AxisFrame(exit, x, up);
  // The axes are the rotation's own matrix, so ToFrame/ToWorld are exact inverses of each other
  // up to rounding and the frame is rigid.
  f.axes = f.rotation.toRotationMatrix();
  return f;
}

const char* ToString(TransferRepresentation r) {
  return r == TransferRepresentation::kPaper ? "paper" : "progress";
}

namespace {

struct ProgressEnds {
  Eigen::Vector3d exit, entry, fallback;
};

ProgressEnds ProgressEndsOf(const FrameSpec& spec,
                            const std::function<Pose(const std::string&)>& pose_of) {
  const Pose p = pose_of(spec.from), s = pose_of(spec.to);
  const Frame fp = Frame::FromPose(p), fs = Frame::FromPose(s);
  return {fp.origin + fp.axes * spec.exit, fs.origin + fs.axes * spec.entry,
          s.position - p.position};
}

}  // namespace

Frame BuildFrame(const FrameSpec& spec, const std::function<Pose(const std::string&)>& pose_of) {
  switch (spec.kind) {
    case FrameSpec::Kind::kWorld:
      return Frame{};
    case FrameSpec::Kind::kObject:
      return Frame::FromPose(pose_of(spec.from));
    case FrameSpec::Kind::kTransfer:
      if (spec.transfer == TransferRepresentation::kProgress) {
        const ProgressEnds e = ProgressEndsOf(spec, pose_of);
        return ProgressFrame(e.exit, e.entry, e.fallback);
      }
      return TransferFrame(pose_of(spec.from).position, spec.from_hull_m, pose_of(spec.to).position,
                           spec.to_hull_m);
  }
  return Frame{};
}

std::vector<double> ArcLengthProgress(const Trajectory& segment) {
  const auto& s = segment.samples;
  std::vector<double> u(s.size(), 0.0);
  double total = 0.0;
  for (std::size_t j = 1; j < s.size(); ++j) {
    total += (s[j].pose.position - s[j - 1].pose.position).norm();
    u[j] = total;
  }
  if (s.size() < 2) return u;
  for (std::size_t j = 1; j < s.size(); ++j) {
    u[j] = total > 0.0 ? u[j] / total : static_cast<double>(j) / static_cast<double>(s.size() - 1);
  }
  u.back() = 1.0;
  return u;
}

namespace {

/// Calls emit(j, world pose of sample j) for every sample of the segment (SegmentToWorld).
template <class Emit>
void MapSegment(const FrameSpec& spec, const Trajectory& segment,
                const std::function<Pose(const std::string&)>& pose_of, Emit&& emit) {
  if (spec.kind != FrameSpec::Kind::kTransfer ||
      spec.transfer != TransferRepresentation::kProgress) {
    const Frame frame = BuildFrame(spec, pose_of);
    for (std::size_t j = 0; j < segment.size(); ++j) {
      emit(j, frame.ToWorld(segment.samples[j].pose));
    }
    return;
  }
  const ProgressEnds e = ProgressEndsOf(spec, pose_of);
  const Frame frame = ProgressFrame(e.exit, e.entry, e.fallback);
  const double new_length = (e.entry - e.exit).norm();
  const double extra = new_length - spec.length_m;
  std::vector<double> u;
  if (extra != 0.0) u = ArcLengthProgress(segment);
  for (std::size_t j = 0; j < segment.size(); ++j) {
    Pose local = segment.samples[j].pose;
    if (extra != 0.0) local.position.x() += u[j] * extra;
    emit(j, frame.ToWorld(local));
  }
}

}  // namespace

std::vector<Pose> SegmentToWorld(const FrameSpec& spec, const Trajectory& segment,
                                 const std::function<Pose(const std::string&)>& pose_of) {
  std::vector<Pose> out;
  out.reserve(segment.size());
  MapSegment(spec, segment, pose_of, [&](std::size_t, const Pose& p) { out.push_back(p); });
  return out;
}

Trajectory SegmentTrajectoryToWorld(const FrameSpec& spec, const Trajectory& segment,
                                    const std::function<Pose(const std::string&)>& pose_of,
                                    double t0_s) {
  Trajectory out;
  out.samples.reserve(segment.size());
  MapSegment(spec, segment, pose_of, [&](std::size_t j, const Pose& p) {
    const TrajectorySample& s = segment.samples[j];
    out.samples.push_back({t0_s + s.t_s, p, s.gripper});
  });
  return out;
}

double ProgressLength(const FrameSpec& spec,
                      const std::function<Pose(const std::string&)>& pose_of) {
  const ProgressEnds e = ProgressEndsOf(spec, pose_of);
  return (e.entry - e.exit).norm();
}

}  // namespace robosched
