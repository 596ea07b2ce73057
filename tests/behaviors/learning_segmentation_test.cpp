// Segmentation (Sec. 3.1): U, W, segments; optimized pipeline == scalar reference.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "learning_test_util.hpp"
#include "robosched/behaviors/learning/demo_generator.hpp"
#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/behaviors/learning/segmentation.hpp"
#include "robosched/common/random.hpp"

namespace robosched::learning {
namespace {

void ExpectEqualsReference(const std::vector<ReferenceFrame>& frames, const SampleSet& s,
                           const DistanceFunction& dist) {
  const Segmentation opt = SegmentDemonstration(frames, s, dist);
  const auto u = reference::Segmentation(frames, s, dist);
  const auto w = reference::Weights(u);
  const auto segs = reference::Segments(w);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (std::size_t j = 0; j < s.size(); ++j) {
      mismatches += opt.u(i, j) != u(i, j);
      mismatches += opt.w(i, j) != w(i, j);
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(opt.segments, segs);
}

// Random samples around frames, with exact ties planted: samples on frame origins, samples
// equidistant to two frames, and a duplicated frame.
TEST(LearningSegmentation, OptimizedEqualsScalarReferenceExactly) {
  Random rng(7);
  std::vector<ReferenceFrame> frames;
  for (int i = 0; i < 10; ++i) {
    ReferenceFrame f;
    f.ref = fmt::format("f{}", i);
    f.origin = {rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), rng.Uniform(0.0, 0.4)};
    f.d_max_m = rng.Uniform(0.02, 0.2);
    f.time_s = rng.Uniform(0.0, 30.0);
    frames.push_back(f);
  }
  frames[7].origin = frames[3].origin;   // identical distances for every sample
  frames[5].origin = -frames[4].origin;  // the world origin is equidistant to 4 and 5
  SampleSet s;
  const std::size_t n = 5000;  // spans several blocks of the optimized pipeline
  for (std::size_t j = 0; j < n; ++j) {
    Eigen::Vector3d p(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.6, 0.6), rng.Uniform(-0.1, 0.5));
    if (j % 97 == 0) p = frames[j % 10].origin;
    if (j % 89 == 0) p = Eigen::Vector3d::Zero();
    if (j % 83 == 0) p = frames[j % 10].origin + Eigen::Vector3d(1e-17, 0, 0);
    s.t.push_back(0.01 * static_cast<double>(j));
    s.x.push_back(p.x());
    s.y.push_back(p.y());
    s.z.push_back(p.z());
  }
  ExpectEqualsReference(frames, s, EuclideanDistance());
  ExpectEqualsReference(frames, s, TemporalDistance(0.05));
  // The shipped demonstrations too.
  for (const char* task : {"pick_red", "pick_green", "pick_blue"}) {
    const auto demo = testing::DemoTrajectory(task);
    ExpectEqualsReference(BuildReferenceFrames(testing::DemoScene(task)), SampleSet::From(demo),
                          EuclideanDistance());
  }
}

TEST(LearningSegmentation, TiesGoToTheLowestFrameIndex) {
  std::vector<ReferenceFrame> frames(2);
  frames[0].origin = {1, 0, 0};
  frames[1].origin = {-1, 0, 0};
  frames[0].d_max_m = frames[1].d_max_m = 2.0;
  SampleSet s;
  s.t = {0.0};
  s.x = {0.0};
  s.y = {0.0};
  s.z = {0.0};
  EXPECT_EQ(ComputeSegmentationMatrix(frames, s, EuclideanDistance()).frame[0], 0);
  std::swap(frames[0], frames[1]);
  EXPECT_EQ(ComputeSegmentationMatrix(frames, s, EuclideanDistance()).frame[0], 0);
}

// A 1-D path: near f0, gap, near f1, gap, brief return into f1, leave for good (detach).
TEST(LearningSegmentation, TransferColumnsAndDetach) {
  std::vector<ReferenceFrame> frames(2);
  frames[0].origin = {0, 0, 0};
  frames[1].origin = {1, 0, 0};
  frames[0].d_max_m = frames[1].d_max_m = 0.25;
  SampleSet s;
  const std::vector<double> xs = {0.35, 0.0, 0.1, 0.2, 0.5, 0.6, 0.9, 1.0, 1.3, 1.1, 1.5, 1.6};
  for (std::size_t j = 0; j < xs.size(); ++j) {
    s.t.push_back(static_cast<double>(j));
    s.x.push_back(xs[j]);
    s.y.push_back(0.0);
    s.z.push_back(0.0);
  }
  const Segmentation seg = SegmentDemonstration(frames, s);
  const std::vector<int> u = {kNoFrame, 0, 0,        0, kNoFrame, kNoFrame,
                              1,        1, kNoFrame, 1, kNoFrame, kNoFrame};
  EXPECT_EQ(seg.u.frame, u);
  EXPECT_EQ(seg.w(0, 4), 0.5);
  EXPECT_EQ(seg.w(1, 4), 0.5);
  EXPECT_EQ(seg.w(1, 8), 1.0);   // left and re-entered the same hull: u_p == u_s
  EXPECT_EQ(seg.w(1, 11), 1.0);  // detach: last referenced frame
  EXPECT_EQ(seg.w(0, 0), 1.0);   // before the first assigned column: its frame
  ASSERT_EQ(seg.segments.size(), 3u);
  EXPECT_EQ(seg.segments[0], (Segment{Segment::Kind::kObject, 0, 4, 0, 0}));
  EXPECT_EQ(seg.segments[1], (Segment{Segment::Kind::kTransfer, 4, 6, 0, 1}));
  EXPECT_EQ(seg.segments[2], (Segment{Segment::Kind::kObject, 6, 12, 1, 1}));
}

TEST(LearningSegmentation, NoSampleInAnyHullIsAnError) {
  std::vector<ReferenceFrame> frames(1);
  frames[0].d_max_m = 0.01;
  SampleSet s;
  s.t = {0, 1};
  s.x = {1, 2};
  s.y = {0, 0};
  s.z = {0, 0};
  EXPECT_THROW(SegmentDemonstration(frames, s), std::invalid_argument);
}

// Expected structure of a pick-and-place demo: start (arm), transfer, object, transfer, bin (with
// the detach motion above it, assigned to the last frame). Object and transfer segments alternate.
void ExpectPickAndPlaceStructure(const Segmentation& seg, std::size_t n) {
  const int obj = 0, bin = 1, arm = 2;
  using K = Segment::Kind;
  const std::vector<std::tuple<K, int, int>> expected = {{K::kObject, arm, arm},
                                                         {K::kTransfer, arm, obj},
                                                         {K::kObject, obj, obj},
                                                         {K::kTransfer, obj, bin},
                                                         {K::kObject, bin, bin}};
  ASSERT_EQ(seg.segments.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(seg.segments[k].kind, std::get<0>(expected[k])) << "segment " << k;
    EXPECT_EQ(seg.segments[k].frame, std::get<1>(expected[k])) << "segment " << k;
    EXPECT_EQ(seg.segments[k].to_frame, std::get<2>(expected[k])) << "segment " << k;
    EXPECT_GT(seg.segments[k].size(), 20u) << "segment " << k;
  }
  EXPECT_EQ(seg.segments.front().begin, 0u);
  EXPECT_EQ(seg.segments.back().end, n);
}

TEST(LearningSegmentation, ShippedDemosSegmentAsExpected) {
  for (const char* task : {"pick_red", "pick_green", "pick_blue"}) {
    SCOPED_TRACE(task);
    const auto demo = testing::DemoTrajectory(task);
    ExpectPickAndPlaceStructure(
        SegmentDemonstration(BuildReferenceFrames(testing::DemoScene(task)), SampleSet::From(demo)),
        demo.size());
  }
}

// Jitter, dropouts and a shakier hand than the defaults still give the same structure.
TEST(LearningSegmentation, JitterAndUnevenSamplingSegmentSensibly) {
  DemoParams p;
  p.period_jitter = 0.6;
  p.dropout_probability = 0.1;
  p.tremor_amplitude_m = 0.002;
  p.sensor_noise_m = 0.0005;
  for (const auto& task : DefaultDemoTasks()) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(fmt::format("{} seed {}", task.name, seed));
      const Trajectory demo = GenerateDemo(task, p, seed);
      double min_dt = 1e9, max_dt = 0;
      for (std::size_t j = 1; j < demo.size(); ++j) {
        const double dt = demo.samples[j].t_s - demo.samples[j - 1].t_s;
        min_dt = std::min(min_dt, dt);
        max_dt = std::max(max_dt, dt);
      }
      EXPECT_LT(min_dt, 0.006);  // the recording is really uneven
      EXPECT_GT(max_dt, 0.018);
      ExpectPickAndPlaceStructure(
          SegmentDemonstration(BuildReferenceFrames(task.scene), SampleSet::From(demo)),
          demo.size());
    }
  }
}

TEST(LearningGenerator, SeededAndPortable) {
  const auto tasks = DefaultDemoTasks();
  const Trajectory a = GenerateDemo(tasks[0], {}, 42), b = GenerateDemo(tasks[0], {}, 42);
  const Trajectory c = GenerateDemo(tasks[0], {}, 43);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j)
    EXPECT_EQ(a.samples[j].pose.position, b.samples[j].pose.position);
  EXPECT_NE(a.samples[10].pose.position, c.samples[10].pose.position);
  // Gripper closes once and opens once; starts at home, ends with the detach above the bin.
  int closes = 0, opens = 0;
  for (std::size_t j = 1; j < a.size(); ++j) {
    closes += a.samples[j - 1].gripper < 0.5 && a.samples[j].gripper >= 0.5;
    opens += a.samples[j - 1].gripper >= 0.5 && a.samples[j].gripper < 0.5;
  }
  EXPECT_EQ(closes, 1);
  EXPECT_EQ(opens, 1);
  EXPECT_LT((a.samples.front().pose.position - DefaultHomePose().position).norm(), 0.005);
  EXPECT_GT((a.samples.back().pose.position - DefaultHomePose().position).norm(), 0.1);
}

}  // namespace
}  // namespace robosched::learning
