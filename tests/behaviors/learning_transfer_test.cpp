// Transfer representations (docs/learning.md, "Transfer representations"): the robust default
// (arc-length progress between the demonstrated exit and entry points) against the paper's
// stretched frame, on seeded random pick-and-place scenes; retiming and the quality report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "learning_test_util.hpp"
#include "robosched/behaviors/behavior_io.hpp"
#include "robosched/behaviors/learning/demo_generator.hpp"
#include "robosched/behaviors/learning/demo_import.hpp"
#include "robosched/behaviors/learning/generalization.hpp"
#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/common/random.hpp"

namespace robosched::learning {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

SceneObject Object(const std::string& id, const std::string& type, const Eigen::Vector3d& size,
                   const Eigen::Vector3d& centre, double yaw) {
  SceneObject o;
  o.resource.id = id;
  o.resource.type = type;
  o.resource.features["color"] = "red";
  o.resource.pose.position = centre;
  o.resource.pose.orientation = YawRotation(yaw);
  o.resource.size_m = size;
  o.hull_radius_m = 0.5 * size.norm() + 0.05;
  return o;
}

/// A cube and a bin whose hulls are `gap` apart, the bin in direction `dir_yaw` from the cube.
Scene PickPlaceScene(double gap, double dir_yaw, double cube_yaw) {
  Scene s;
  s.tcp_start = DefaultHomePose();
  const Eigen::Vector3d cube_size(0.05, 0.05, 0.05), bin_size(0.2, 0.2, 0.08);
  SceneObject cube = Object("cube", "cube", cube_size, {0.42, 0.15, 0.025}, cube_yaw);
  const double d = cube.hull_radius_m + (0.5 * bin_size.norm() + 0.05) + gap;
  const Eigen::Vector3d bin_c = Eigen::Vector3d(0.42, 0.15, 0.04) +
                                d * Eigen::Vector3d(std::cos(dir_yaw), std::sin(dir_yaw), 0.0);
  s.objects.push_back(cube);
  s.objects.push_back(Object("bin", "bin", bin_size, bin_c, 0.0));
  return s;
}

double HullGap(const Scene& s) {
  const auto& a = s.objects[0];
  const auto& b = s.objects[1];
  return (a.resource.pose.position - b.resource.pose.position).norm() - a.hull_radius_m -
         b.hull_radius_m;
}

double CentreDistance(const Scene& s) {
  return (s.objects[0].resource.pose.position - s.objects[1].resource.pose.position).norm();
}

/// Index of the first sample at which the gripper crosses 0.5 upwards (close) or downwards.
std::size_t Crossing(const Trajectory& t, bool close) {
  for (std::size_t j = 1; j < t.size(); ++j) {
    const double g0 = t.samples[j - 1].gripper, g1 = t.samples[j].gripper;
    if (close ? (g0 < 0.5 && g1 >= 0.5) : (g0 >= 0.5 && g1 < 0.5)) return j;
  }
  return t.size();
}

double PathLength(const Trajectory& t, std::size_t a, std::size_t b) {
  double len = 0.0;
  for (std::size_t j = a; j < b; ++j) {
    len += (t.samples[j + 1].pose.position - t.samples[j].pose.position).norm();
  }
  return len;
}

struct Peak {
  double linear = 0.0, angular = 0.0;
};

Peak PeakSpeed(const Trajectory& t, std::size_t a, std::size_t b) {
  Peak p;
  for (std::size_t j = a; j < b; ++j) {
    const double dt = t.samples[j + 1].t_s - t.samples[j].t_s;
    if (dt <= 0.0) continue;
    p.linear = std::max(p.linear,
                        (t.samples[j + 1].pose.position - t.samples[j].pose.position).norm() / dt);
    p.angular = std::max(
        p.angular,
        AngleBetween(t.samples[j].pose.orientation, t.samples[j + 1].pose.orientation) / dt);
  }
  return p;
}

/// Worst distance of samples [a, b] from the straight line between samples a and b.
double Deviation(const Trajectory& t, std::size_t a, std::size_t b) {
  const Eigen::Vector3d p = t.samples[a].pose.position, q = t.samples[b].pose.position;
  const Eigen::Vector3d pq = q - p;
  double worst = 0.0;
  for (std::size_t j = a; j <= b; ++j) {
    const Eigen::Vector3d x = t.samples[j].pose.position;
    const double s =
        pq.squaredNorm() > 0.0 ? std::clamp((x - p).dot(pq) / pq.squaredNorm(), 0.0, 1.0) : 0.0;
    worst = std::max(worst, (x - (p + s * pq)).norm());
  }
  return worst;
}

/// The angular speed limit of a reproduced segment (docs/learning.md, "Timing"): the
/// demonstrated peak, but at least the extra rotation of the reproduction (the angle between its
/// net rotation and the demonstration's) spread along the reproduced path at the linear limit.
double AngularLimit(const Trajectory& demo, const Trajectory& r, std::size_t a, std::size_t b,
                    double linear_limit) {
  const Eigen::Quaterniond net_demo =
      demo.samples[a].pose.orientation.conjugate() * demo.samples[b].pose.orientation;
  const Eigen::Quaterniond net_r =
      r.samples[a].pose.orientation.conjugate() * r.samples[b].pose.orientation;
  const double extra = AngleBetween(net_demo, net_r);
  const double len = PathLength(r, a, b);
  double floor = 0.0;
  if (extra > 0.0) {
    floor = len > 1e-12 ? extra * linear_limit / len
                        : extra / (demo.samples[b].t_s - demo.samples[a].t_s);
  }
  return std::max(PeakSpeed(demo, a, b).angular, floor);
}

struct Outcome {
  bool path_ok = true, speed_ok = true, hull_ok = true, exact_ok = true;
  double path_ratio = 0.0;               ///< transport length over the demonstration's
  double distance_ratio = 0.0;           ///< d' / d, object centre distances
  double fixed_m = 0.0;                  ///< transport length of the demo's object-frame segments
  double demo_len_m = 0.0, len_m = 0.0;  ///< transport lengths, m
  double speed_ratio = 0.0, angular_ratio = 0.0;  ///< worst peak over its limit
  double peak_angular = 0.0;                      ///< worst reproduced angular speed, rad/s
  double hull_excess_m = -1.0;                    ///< worst deviation beyond the demonstration's, m
};

/// Learns `demo` in `scene` with `transfer`, reproduces in `moved` and checks the properties.
Outcome Check(const Trajectory& demo, const Scene& scene, const Scene& moved,
              TransferRepresentation transfer) {
  LearnOptions opt;
  opt.name = "pick";
  opt.transfer = transfer;
  const LearnedDemonstration l = Learn(demo, scene, opt);
  const Trajectory r = Generalize(l.behavior, moved, {}, &scene);
  Outcome o;
  EXPECT_EQ(r.size(), demo.size());
  if (r.size() != demo.size()) return o;
  const std::size_t close = Crossing(demo, true), open = Crossing(demo, false);
  EXPECT_LT(close, open);
  EXPECT_EQ(Crossing(r, true), close);
  EXPECT_EQ(Crossing(r, false), open);
  const auto& segs = l.segmentation.segments;
  // Transport (close to open) within 1.25x the demo's times the ratio of the new to the old
  // centre distance. The grasp-side and release-side object-frame motions inside the transport
  // (the lift inside the cube's hull, the lowering inside the bin's) keep their length exactly,
  // so when the objects come much closer only the rest can shrink: the bound is 1.25 x (fixed +
  // rest x d'/d) with `fixed` those object-frame lengths, which is the bound whenever d'
  // >= d and the tightest one a reproduction that keeps grasp and release exact can meet.
  const double demo_len = PathLength(demo, close, open), len = PathLength(r, close, open);
  o.distance_ratio = CentreDistance(moved) / CentreDistance(scene);
  o.path_ratio = len / demo_len;
  o.demo_len_m = demo_len;
  o.len_m = len;
  for (const auto& s : segs) {
    if (s.kind != Segment::Kind::kObject) continue;
    const std::size_t a = std::max(s.begin, close), b = std::min(s.end, open);
    if (a < b) o.fixed_m += PathLength(demo, a, b);
  }
  const double bound = o.distance_ratio >= 1.0
                           ? 1.25 * demo_len * o.distance_ratio
                           : 1.25 * (o.fixed_m + (demo_len - o.fixed_m) * o.distance_ratio);
  o.path_ok = len <= bound;
  // Peak linear speed within the demonstration's, peak angular speed within its limit, and no
  // sample farther from the hull of its segment's end points than the demonstration's + margin,
  // segment by segment.
  for (const auto& s : segs) {
    const std::size_t last = std::min(s.end, demo.size() - 1);
    const Peak d = PeakSpeed(demo, s.begin, last), p = PeakSpeed(r, s.begin, last);
    const double w_lim = AngularLimit(demo, r, s.begin, last, d.linear);
    o.speed_ratio = std::max(o.speed_ratio, d.linear > 0.0 ? p.linear / d.linear : 0.0);
    o.angular_ratio = std::max(o.angular_ratio, w_lim > 0.0 ? p.angular / w_lim : 0.0);
    o.peak_angular = std::max(o.peak_angular, p.angular);
    o.hull_excess_m =
        std::max(o.hull_excess_m, Deviation(r, s.begin, last) - Deviation(demo, s.begin, last));
  }
  o.speed_ok = o.speed_ratio <= 1.0 + 1e-6 && o.angular_ratio <= 1.0 + 1e-6;
  o.hull_ok = o.hull_excess_m <= kHullMarginM;
  // Grasp exact relative to the moved cube, release exact relative to the bin.
  const Pose cube0 = scene.objects[0].resource.pose, cube1 = moved.objects[0].resource.pose;
  const Pose bin0 = scene.objects[1].resource.pose, bin1 = moved.objects[1].resource.pose;
  const Pose g0 = cube0.Inverse() * demo.samples[close].pose;
  const Pose g1 = cube1.Inverse() * r.samples[close].pose;
  const Pose r0 = bin0.Inverse() * demo.samples[open].pose;
  const Pose r1 = bin1.Inverse() * r.samples[open].pose;
  o.exact_ok = (g0.position - g1.position).norm() < 1e-9 &&
               AngleBetween(g0.orientation, g1.orientation) < 1e-9 &&
               (r0.position - r1.position).norm() < 1e-9 &&
               AngleBetween(r0.orientation, r1.orientation) < 1e-9;
  return o;
}

// Seeded random scenes: demonstration hull gaps 0-50 cm, straight, arched or spiral transfers,
// with or without orientation tremor (a demonstration that never rotates is the hard case for
// the angular limit), the cube moved up to 40 cm in any direction and turned by any yaw (scenes
// where the moved hulls would overlap are redrawn).
TEST(LearningTransfer, ProgressTransferHoldsOnRandomScenes) {
  robosched::Random rng(17);
  int paper_failures = 0, checked = 0, literal_misses = 0;
  double worst_path = 0.0;
  for (int i = 0; i < 60; ++i) {
    SCOPED_TRACE(i);
    const double gap = rng.Uniform(0.0, 0.5);
    const Scene scene = PickPlaceScene(gap, rng.Uniform(-std::numbers::pi, std::numbers::pi),
                                       rng.Uniform(-std::numbers::pi, std::numbers::pi));
    DemoTask task{"pick", scene, "cube", "bin", static_cast<TransferShape>(rng.UniformInt(0, 2))};
    DemoParams params;
    if (i % 3 == 0) params.tremor_rotation_rad = 0.0;
    const Trajectory demo = GenerateDemo(task, params, 1000 + static_cast<std::uint64_t>(i));
    Scene moved;
    do {
      const double r = 0.4 * std::sqrt(rng.Uniform01()),
                   a = rng.Uniform(-std::numbers::pi, std::numbers::pi);
      moved = ShiftObject(scene, "cube", {r * std::cos(a), r * std::sin(a), 0.0},
                          rng.Uniform(-std::numbers::pi, std::numbers::pi));
    } while (HullGap(moved) < 0.0);
    const Outcome p = Check(demo, scene, moved, TransferRepresentation::kProgress);
    EXPECT_TRUE(p.path_ok) << "gap " << gap << " path " << p.len_m << " m, demo " << p.demo_len_m
                           << " m, d'/d " << p.distance_ratio << " fixed " << p.fixed_m;
    EXPECT_TRUE(p.speed_ok) << "gap " << gap << " linear " << p.speed_ratio << " angular "
                            << p.angular_ratio;
    EXPECT_TRUE(p.hull_ok) << "gap " << gap << " excess " << p.hull_excess_m;
    EXPECT_TRUE(p.exact_ok) << "gap " << gap;
    if (p.path_ratio > 1.25 * p.distance_ratio) ++literal_misses;
    worst_path = std::max(worst_path, p.path_ratio / (1.25 * p.distance_ratio));
    const Outcome q = Check(demo, scene, moved, TransferRepresentation::kPaper);
    EXPECT_TRUE(q.exact_ok);  // the paper's frame also keeps grasp and release exact
    if (!q.path_ok || !q.speed_ok || !q.hull_ok) ++paper_failures;
    ++checked;
  }
  EXPECT_EQ(checked, 60);
  // The same checks do fail for the paper's frame on some of these scenes.
  EXPECT_GT(paper_failures, 0);
  std::printf("literal bound 1.25 d'/d missed on %d of 60 scenes (worst ratio %.3f)\n",
              literal_misses, worst_path);
}

// The hard case: hulls 8 cm apart in the demonstration, the cube then moved 18 cm further away
// and turned by 90 degrees.
struct HardCase {
  Scene scene, moved;
  Trajectory demo;
};

HardCase MakeHardCase() {
  HardCase h;
  h.scene = PickPlaceScene(0.08, 0.5 * std::numbers::pi, 0.0);
  DemoTask task{"pick", h.scene, "cube", "bin", TransferShape::kArched};
  h.demo = GenerateDemo(task, DemoParams{}, 99);
  h.moved = ShiftObject(h.scene, "cube", {0.0, -0.18, 0.0}, 90.0 * kDeg);
  return h;
}

TEST(LearningTransfer, HardCaseProgressStaysFaithfulWherePaperOvershoots) {
  const HardCase h = MakeHardCase();
  const Outcome progress = Check(h.demo, h.scene, h.moved, TransferRepresentation::kProgress);
  EXPECT_TRUE(progress.path_ok && progress.speed_ok && progress.hull_ok && progress.exact_ok)
      << progress.path_ratio;
  const Outcome paper = Check(h.demo, h.scene, h.moved, TransferRepresentation::kPaper);
  EXPECT_FALSE(paper.hull_ok);  // thrown behind the cut points
  EXPECT_GT(paper.path_ratio, progress.path_ratio);
}

// The hard case as a user imports it: keyframes (minimum jerk) whose orientation never changes,
// so the demonstration's peak angular speed is 0 and the limit is the floor alone. Turning the
// cube by 90 degrees used to rotate the TCP within the 0.5 s blend windows at up to 13.8 rad/s.
TEST(LearningTransfer, NonRotatingDemonstrationTurnsWithinTheAngularFloor) {
  const Trajectory demo =
      ParseKeyframeCsv(testing::kHardCaseKeyframes, "keys.csv", QuaternionOrder::kWxyz,
                       KeyframeInterpolation::kMinimumJerk, 100.0);
  Scene scene;
  scene.tcp_start = DefaultHomePose();
  scene.objects.push_back(Object("cube", "cube", {0.05, 0.05, 0.05}, {0.42, 0.15, 0.025}, 0.0));
  scene.objects.push_back(Object("bin", "bin", {0.2, 0.2, 0.08}, {0.42, 0.52, 0.04}, 0.0));
  scene.objects[0].hull_radius_m = 0.09;
  scene.objects[1].hull_radius_m = 0.2;
  EXPECT_EQ(PeakSpeed(demo, 0, demo.size() - 1).angular, 0.0);
  const Scene moved = ShiftObject(scene, "cube", {0.0, -0.18, 0.0}, 90.0 * kDeg);
  const Outcome o = Check(demo, scene, moved, TransferRepresentation::kProgress);
  EXPECT_TRUE(o.speed_ok) << "linear " << o.speed_ratio << " angular " << o.angular_ratio;
  EXPECT_TRUE(o.path_ok && o.hull_ok && o.exact_ok);
  EXPECT_GT(o.peak_angular, 0.0);  // it does turn with the cube
  // Spread along the transfers, the turn needs no more than its floor: 90 degrees over each
  // transfer (0.25 and 0.44 m) at the demonstrated peak linear speed (0.19 and 0.30 m/s).
  EXPECT_LT(o.peak_angular, 1.3);
  LearnOptions opt;
  opt.name = "pick";
  const LearnedDemonstration l = Learn(demo, scene, opt);
  const Trajectory r = Generalize(l.behavior, moved, {}, &scene);
  // It costs little time: the longer cube -> bin transfer is retimed to the demonstrated peak
  // linear speed, and the turns add at most a few tenths of a second.
  EXPECT_LT(r.Duration(), demo.Duration() + 1.0);
  // The paper's frame keeps its blend windows and is retimed only against an explicit limit.
  opt.transfer = TransferRepresentation::kPaper;
  const Behavior paper = Learn(demo, scene, opt).behavior;
  const Trajectory fast = Generalize(paper, moved, {}, &scene);
  EXPECT_GT(PeakSpeed(fast, 0, fast.size() - 1).angular, 5.0);
  GeneralizeOptions limited;
  limited.max_speed.angular_rps = 1.0;
  const Trajectory slow = Generalize(paper, moved, limited, &scene);
  EXPECT_LE(PeakSpeed(slow, 0, slow.size() - 1).angular, 1.0 * (1.0 + 1e-9));
}

TEST(LearningTransfer, QualityReportWarnsForThePaperFrameOnTheHardCase) {
  const HardCase h = MakeHardCase();
  for (auto transfer : {TransferRepresentation::kProgress, TransferRepresentation::kPaper}) {
    SCOPED_TRACE(ToString(transfer));
    LearnOptions opt;
    opt.name = "pick";
    opt.transfer = transfer;
    const LearnedDemonstration l = Learn(h.demo, h.scene, opt);
    const FramePoses demo_poses = MatchScene(l.behavior, h.scene, &h.scene).poses;
    const FramePoses poses = MatchScene(l.behavior, h.moved, &h.scene).poses;
    const QualityReport same = AssessReproduction(l.behavior, demo_poses, demo_poses);
    ASSERT_EQ(same.segments.size(), l.segmentation.segments.size());
    EXPECT_TRUE(same.warnings.empty());
    for (const auto& q : same.segments) {
      EXPECT_NEAR(q.stretch, 1.0, 1e-9);
      EXPECT_NEAR(q.length_m, q.demo_length_m, 1e-9);
      EXPECT_GT(q.duration_s, 0.0);
    }
    const QualityReport r = AssessReproduction(l.behavior, poses, demo_poses);
    bool hull_warning = false;
    for (const auto& w : r.warnings) hull_warning |= w.find("leaves the hull") != std::string::npos;
    EXPECT_EQ(hull_warning, transfer == TransferRepresentation::kPaper);
    const std::string json = QualityReportJson(r);
    EXPECT_NE(json.find("\"peak_speed_mps\""), std::string::npos);
    EXPECT_NE(json.find(ToString(transfer)), std::string::npos);
  }
}

TEST(LearningTransfer, StretchedTransferIsRetimedToTheDemonstratedPeakSpeed) {
  const HardCase h = MakeHardCase();
  const LearnedDemonstration l = Learn(h.demo, h.scene, {});
  const Scene far = ShiftObject(h.scene, "cube", {0.0, -0.35, 0.0}, 0.0);
  const Trajectory r = Generalize(l.behavior, far, {}, &h.scene);
  GeneralizeOptions keep;
  keep.retime = false;
  const Trajectory fast = Generalize(l.behavior, far, keep, &h.scene);
  const Peak demo = PeakSpeed(h.demo, 0, h.demo.size() - 1);
  EXPECT_GT(PeakSpeed(fast, 0, fast.size() - 1).linear, 1.2 * demo.linear);  // would speed up
  EXPECT_LE(PeakSpeed(r, 0, r.size() - 1).linear, demo.linear * (1.0 + 1e-9));
  EXPECT_GT(r.Duration(), h.demo.Duration() + 0.5);
  EXPECT_DOUBLE_EQ(fast.Duration(), h.demo.Duration());
  for (std::size_t j = 0; j + 1 < r.size(); ++j) {
    ASSERT_GE(r.samples[j + 1].t_s, r.samples[j].t_s) << j;
  }
  // A behavior's max_speed is the limit instead.
  std::string text = SaveBehavior(l.behavior);
  text.insert(text.find("transitions:"), "max_speed: {linear_mps: 0.05, angular_rps: 0.5}\n");
  const Behavior limited = ParseBehavior(text, "limited.yaml");
  ASSERT_TRUE(limited.max_speed().linear_mps.has_value());
  EXPECT_EQ(*limited.max_speed().linear_mps, 0.05);
  const Trajectory slow = Generalize(limited, far, {}, &h.scene);
  const Peak ps = PeakSpeed(slow, 0, slow.size() - 1);
  EXPECT_LE(ps.linear, 0.05 * (1.0 + 1e-9));
  EXPECT_LE(ps.angular, 0.5 * (1.0 + 1e-9));
  const Behavior again = ParseBehavior(SaveBehavior(limited), "again.yaml");
  EXPECT_EQ(again.max_speed().linear_mps, limited.max_speed().linear_mps);
  EXPECT_EQ(again.max_speed().angular_rps, limited.max_speed().angular_rps);
  EXPECT_EQ(SaveBehavior(again), SaveBehavior(limited));
}

}  // namespace
}  // namespace robosched::learning
