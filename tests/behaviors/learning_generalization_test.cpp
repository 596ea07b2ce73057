// Generalization (Sec. 3.2): frames, matching, reproduction and blending.
#include <gtest/gtest.h>

#include <numbers>

#include "learning_test_util.hpp"
#include "robosched/behaviors/learning/generalization.hpp"
#include "robosched/behaviors/learning/learner.hpp"

namespace robosched::learning {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Rotation angle between two orientations, well conditioned near 0 (acos of the dot is not).
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

struct Learned {
  Trajectory demo;
  Scene scene;
  LearnedDemonstration learned;
};

Learned LearnShipped(const std::string& task,
                     TransferRepresentation transfer = TransferRepresentation::kProgress) {
  Learned l{testing::DemoTrajectory(task), testing::DemoScene(task), {}};
  LearnOptions opt;
  opt.name = task;
  opt.transfer = transfer;
  l.learned = Learn(l.demo, l.scene, opt);
  return l;
}

constexpr TransferRepresentation kBoth[] = {TransferRepresentation::kProgress,
                                            TransferRepresentation::kPaper};

const Segment& SegmentOf(const Learned& l, Segment::Kind kind, const std::string& from,
                         const std::string& to = "") {
  for (const auto& s : l.learned.segmentation.segments) {
    if (s.kind == kind && l.learned.frames[static_cast<std::size_t>(s.frame)].ref == from &&
        (to.empty() || l.learned.frames[static_cast<std::size_t>(s.to_frame)].ref == to)) {
      return s;
    }
  }
  throw std::logic_error("no such segment");
}

TEST(LearningGeneralization, DemoSceneReturnsTheDemo) {
  for (const auto transfer : kBoth) {
    for (const char* task : {"pick_red", "pick_green", "pick_blue"}) {
      SCOPED_TRACE(task);
      SCOPED_TRACE(ToString(transfer));
      const Learned l = LearnShipped(task, transfer);
      const Trajectory r = Generalize(l.learned.behavior, l.scene);
      ASSERT_EQ(r.size(), l.demo.size());
      for (std::size_t j = 0; j < r.size(); ++j) {
        ASSERT_NEAR(r.samples[j].t_s, l.demo.samples[j].t_s, 1e-12) << j;
        ASSERT_LT((r.samples[j].pose.position - l.demo.samples[j].pose.position).norm(), 1e-9) << j;
        ASSERT_LT(AngleBetween(r.samples[j].pose.orientation, l.demo.samples[j].pose.orientation),
                  1e-9)
            << j;
        ASSERT_EQ(r.samples[j].gripper, l.demo.samples[j].gripper) << j;
      }
    }
  }
}

TEST(LearningGeneralization, RigidMotionAboutVerticalAxisMovesTheReproduction) {
  for (const auto transfer : kBoth) {
    SCOPED_TRACE(ToString(transfer));
    const Learned l = LearnShipped("pick_blue", transfer);
    const Eigen::Vector3d d(0.05, -0.12, 0.02);
    const double yaw = 37.0 * kDeg;
    const Eigen::Quaterniond rz = YawRotation(yaw);
    const Trajectory r = Generalize(l.learned.behavior, TransformScene(l.scene, d, yaw));
    ASSERT_EQ(r.size(), l.demo.size());
    for (std::size_t j = 0; j < r.size(); ++j) {
      const Eigen::Vector3d p = rz * l.demo.samples[j].pose.position + d;
      ASSERT_LT((r.samples[j].pose.position - p).norm(), 1e-9) << j;
      ASSERT_LT(
          AngleBetween(r.samples[j].pose.orientation, rz * l.demo.samples[j].pose.orientation),
          1e-9)
          << j;
      ASSERT_NEAR(r.samples[j].t_s, l.demo.samples[j].t_s, 1e-9) << j;
    }
  }
}

TEST(LearningGeneralization, ObjectSegmentKeepsItsPoseRelativeToTheObject) {
  for (const auto transfer : kBoth) {
    SCOPED_TRACE(ToString(transfer));
    const Learned l = LearnShipped("pick_red", transfer);
    const Scene moved = ShiftObject(l.scene, "cube_red", {0.08, -0.15, 0.0}, 75.0 * kDeg);
    const Trajectory r = Generalize(l.learned.behavior, moved);
    const Pose old_obj = l.scene.Find("cube_red")->resource.pose;
    const Pose new_obj = moved.Find("cube_red")->resource.pose;
    const Segment& seg = SegmentOf(l, Segment::Kind::kObject, "cube_red");
    double moved_by = 0.0;
    for (std::size_t j = seg.begin; j < seg.end; ++j) {
      const Pose rel_demo = old_obj.Inverse() * l.demo.samples[j].pose;
      const Pose rel_repro = new_obj.Inverse() * r.samples[j].pose;
      ASSERT_LT((rel_demo.position - rel_repro.position).norm(), 1e-9) << j;
      ASSERT_LT(AngleBetween(rel_demo.orientation, rel_repro.orientation), 1e-9) << j;
      moved_by =
          std::max(moved_by, (r.samples[j].pose.position - l.demo.samples[j].pose.position).norm());
    }
    EXPECT_GT(moved_by, 0.1);  // the segment did move with the object
  }
}

// The paper's frame (transfer: paper): every coordinate along x stretches with the gap.
TEST(LearningGeneralization, PaperTransferStretchesAlongItsXAxis) {
  const Learned l = LearnShipped("pick_red", TransferRepresentation::kPaper);
  const Eigen::Vector3d o_p = l.scene.Find("cube_red")->resource.pose.position;
  const Eigen::Vector3d o_s = l.scene.Find("bin_red")->resource.pose.position;
  const double d_p = l.scene.Find("cube_red")->hull_radius_m,
               d_s = l.scene.Find("bin_red")->hull_radius_m;
  Eigen::Vector3d dir = o_s - o_p;
  dir.z() = 0.0;
  dir.normalize();
  const Scene apart = ShiftObject(l.scene, "bin_red", 0.25 * dir, 0.0);
  GeneralizeOptions keep_times;
  keep_times.retime = false;
  const Trajectory r = Generalize(l.learned.behavior, apart, keep_times);
  const Frame f0 = TransferFrame(o_p, d_p, o_s, d_s);
  const Frame f1 = TransferFrame(o_p, d_p, apart.Find("bin_red")->resource.pose.position, d_s);
  const double ratio = f1.axes.col(0).norm() / f0.axes.col(0).norm();
  EXPECT_GT(ratio, 1.3);
  const Segment& seg = SegmentOf(l, Segment::Kind::kTransfer, "cube_red", "bin_red");
  const double window = GeneralizeOptions{}.blend_window_s;
  const double t_begin = l.demo.samples[seg.begin].t_s, t_end = l.demo.samples[seg.end].t_s;
  std::size_t checked = 0;
  for (std::size_t j = seg.begin; j < seg.end; ++j) {
    const double t = l.demo.samples[j].t_s;
    if (t - t_begin < window || t_end - t < window) continue;  // blended near the ends
    const Pose local0 = f0.ToFrame(l.demo.samples[j].pose);
    const Pose local1 = f1.ToFrame(r.samples[j].pose);
    ASSERT_LT((local0.position - local1.position).norm(), 1e-9) << j;  // same local coordinates
    // World offset from the frame origin along the unit x axis scales by the ratio.
    const double x0 =
        (l.demo.samples[j].pose.position - f0.origin).dot(f0.axes.col(0).normalized());
    const double x1 = (r.samples[j].pose.position - f1.origin).dot(f1.axes.col(0).normalized());
    ASSERT_NEAR(x1, ratio * x0, 1e-9) << j;
    ++checked;
  }
  EXPECT_GT(checked, 100u);
}

// Across a blend window the position step is the mapped demo step plus the blended share of the
// boundary offsets: |step_j| <= s |demo step_j| + |D_b| |w_b(j) - w_b(j+1)| + |D_e| |w_e(j) -
// w_e(j+1)| with s >= 1 the stretch of the transfer frame and D_b, D_e the jumps between the
// object-frame and transfer-frame mappings of the boundary samples (what an unblended reproduction
// would show).
TEST(LearningGeneralization, BlendWindowStepsStayWithinBoundOfDemoSteps) {
  const Learned l = LearnShipped("pick_red", TransferRepresentation::kPaper);
  const Scene moved = ShiftObject(ShiftObject(l.scene, "cube_red", {0.1, -0.05, 0.0}, 90.0 * kDeg),
                                  "bin_red", {0.05, 0.1, 0.0}, 45.0 * kDeg);
  const FramePoses old_poses = MatchScene(l.learned.behavior, l.scene).poses;
  const FramePoses new_poses = MatchScene(l.learned.behavior, moved).poses;
  GeneralizeOptions opt;
  opt.retime = false;  // steps measured sample by sample, whatever their times
  const Trajectory blended = Reproduce(l.learned.behavior, new_poses, opt);
  ASSERT_EQ(blended.size(), l.demo.size());
  auto step = [](const Trajectory& t, std::size_t j) {
    return (t.samples[j + 1].pose.position - t.samples[j].pose.position).norm();
  };
  double max_demo_step = 0.0;
  for (std::size_t j = 0; j + 1 < l.demo.size(); ++j)
    max_demo_step = std::max(max_demo_step, step(l.demo, j));
  auto remap = [&](const FrameSpec& spec, const Pose& world) {
    return BuildFrame(spec, new_poses).ToWorld(BuildFrame(spec, old_poses).ToFrame(world)).position;
  };
  std::size_t windows = 0;
  double max_jump = 0.0;
  for (const auto& seg : l.learned.segmentation.segments) {
    if (seg.kind != Segment::Kind::kTransfer) continue;
    const auto& fp = l.learned.frames[static_cast<std::size_t>(seg.frame)];
    const auto& fs = l.learned.frames[static_cast<std::size_t>(seg.to_frame)];
    const FrameSpec tspec{FrameSpec::Kind::kTransfer, fp.ref, fs.ref, fp.d_max_m, fs.d_max_m};
    const FrameSpec pspec{FrameSpec::Kind::kObject, fp.ref, "", 0.0, 0.0};
    const FrameSpec sspec{FrameSpec::Kind::kObject, fs.ref, "", 0.0, 0.0};
    const double s = std::max(1.0, BuildFrame(tspec, new_poses).axes.col(0).norm() /
                                       BuildFrame(tspec, old_poses).axes.col(0).norm());
    const std::size_t b = seg.begin, e = seg.end;  // shared boundary samples
    const double jump_b =
        (remap(pspec, l.demo.samples[b].pose) - remap(tspec, l.demo.samples[b].pose)).norm();
    const double jump_e =
        (remap(sspec, l.demo.samples[e].pose) - remap(tspec, l.demo.samples[e].pose)).norm();
    const double t_b = l.demo.samples[b].t_s, t_e = l.demo.samples[e].t_s;
    const double window = std::min(opt.blend_window_s, 0.5 * (t_e - t_b));
    auto wb = [&](std::size_t j) {
      return BlendWeight((l.demo.samples[j].t_s - t_b) / window, opt.sigmoid_steepness);
    };
    auto we = [&](std::size_t j) {
      return BlendWeight((t_e - l.demo.samples[j].t_s) / window, opt.sigmoid_steepness);
    };
    for (std::size_t j = b; j < e; ++j) {
      const double bound = s * step(l.demo, j) + jump_b * std::abs(wb(j) - wb(j + 1)) +
                           jump_e * std::abs(we(j) - we(j + 1)) + 1e-9;
      ASSERT_LE(step(blended, j), bound) << "sample " << j;
      ASSERT_LE(step(blended, j), 3.0 * max_demo_step) << "sample " << j;
    }
    max_jump = std::max({max_jump, jump_b, jump_e});
    ++windows;
  }
  EXPECT_EQ(windows, 2u);  // arm->object and object->bin transfers, each with two object ends
  // The objects moved enough that an unblended reproduction would jump far beyond the demo's
  // steps (so the bound above is not met trivially).
  EXPECT_GT(max_jump, 5.0 * max_demo_step);
  // And without blending the jump is really there.
  GeneralizeOptions none;
  none.blend_window_s = 0.0;
  none.retime = false;
  const Trajectory raw = Reproduce(l.learned.behavior, new_poses, none);
  double max_raw = 0.0;
  for (std::size_t j = 0; j + 1 < raw.size(); ++j) max_raw = std::max(max_raw, step(raw, j));
  EXPECT_GT(max_raw, 5.0 * max_demo_step);
}

TEST(LearningGeneralization, MatchingByTypeAndFeaturesWithDeterministicTieBreak) {
  const Learned l = LearnShipped("pick_red");
  Scene s = l.scene;
  // Two more red cubes: one near the demo pose, one far; plus a green cube (wrong feature).
  SceneObject near = *s.Find("cube_red");
  near.resource.id = "cube_b";
  near.resource.pose.position += Eigen::Vector3d(0.01, 0.0, 0.0);
  SceneObject far = near;
  far.resource.id = "cube_a";
  far.resource.pose.position += Eigen::Vector3d(0.2, 0.0, 0.0);
  SceneObject green = near;
  green.resource.id = "cube_0";
  green.resource.features["color"] = std::string("green");
  green.resource.pose = s.Find("cube_red")->resource.pose;
  s.objects.erase(s.objects.begin());  // the demo's cube is gone
  s.objects.push_back(far);
  s.objects.push_back(near);
  s.objects.push_back(green);
  EXPECT_EQ(MatchScene(l.learned.behavior, s, &l.scene).object_of.at("cube_red"), "cube_b");
  // Without the demo scene: by id (no object carries the ref's id any more).
  EXPECT_EQ(MatchScene(l.learned.behavior, s).object_of.at("cube_red"), "cube_a");
  // Missing object: the error names it and what it must be.
  Scene no_bin = l.scene;
  no_bin.objects.pop_back();
  try {
    MatchScene(l.learned.behavior, no_bin);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bin_red"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bin{color=red"), std::string::npos) << e.what();
  }
}

TEST(LearningGeneralization, BlendWeightIsASigmoidFromOneToZero) {
  EXPECT_EQ(BlendWeight(0.0, 10.0), 1.0);
  EXPECT_EQ(BlendWeight(1.0, 10.0), 0.0);
  EXPECT_NEAR(BlendWeight(0.5, 10.0), 0.5, 1e-12);
  double prev = 1.0;
  for (int i = 1; i <= 100; ++i) {
    const double w = BlendWeight(i / 100.0, 10.0);
    EXPECT_LE(w, prev);
    prev = w;
  }
}

}  // namespace
}  // namespace robosched::learning
