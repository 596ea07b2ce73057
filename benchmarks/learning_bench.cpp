// Benchmarks of single-shot learning: segmentation (10^5 samples x 10 frames) and generalization
// of a 10^4-sample behavior. Compare with benchmarks/segment_numpy.py (same pipeline in numpy).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "robosched/behaviors/learning/demo_generator.hpp"
#include "robosched/behaviors/learning/generalization.hpp"
#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/behaviors/learning/segmentation.hpp"
#include "robosched/common/random.hpp"

namespace {

using namespace robosched;
using namespace robosched::learning;

// n samples on a random walk through a table workspace; m frames with hulls of 3-15 cm.
struct Problem {
  std::vector<ReferenceFrame> frames;
  SampleSet samples;
};

Problem MakeProblem(std::size_t n, std::size_t m) {
  Random rng(11);
  Problem p;
  for (std::size_t i = 0; i < m; ++i) {
    ReferenceFrame f;
    f.ref = fmt::format("f{}", i);
    f.origin = {rng.Uniform(0.3, 0.7), rng.Uniform(-0.5, 0.5), rng.Uniform(0.0, 0.3)};
    f.d_max_m = rng.Uniform(0.03, 0.15);
    p.frames.push_back(f);
  }
  Eigen::Vector3d x(0.5, 0.0, 0.2);
  for (std::size_t j = 0; j < n; ++j) {
    x += Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()) * 0.003;
    x = x.cwiseMax(Eigen::Vector3d(0.3, -0.5, 0.0)).cwiseMin(Eigen::Vector3d(0.7, 0.5, 0.4));
    p.samples.t.push_back(0.01 * static_cast<double>(j));
    p.samples.x.push_back(x.x());
    p.samples.y.push_back(x.y());
    p.samples.z.push_back(x.z());
  }
  return p;
}

// The whole segmentation: U (relevance, argmax, threshold), W and the segments.
void BM_Segment(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<std::size_t>(state.range(0)),
                                static_cast<std::size_t>(state.range(1)));
  for (auto _ : state) {
    Segmentation s = SegmentDemonstration(p.frames, p.samples);
    benchmark::DoNotOptimize(s.segments.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));
}
BENCHMARK(BM_Segment)->Args({100000, 10})->Args({10000, 10})->Unit(benchmark::kMillisecond);

// The plain scalar reference (dense R, U, W) for comparison.
void BM_SegmentReference(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<std::size_t>(state.range(0)),
                                static_cast<std::size_t>(state.range(1)));
  const EuclideanDistance d;
  for (auto _ : state) {
    auto u = reference::Segmentation(p.frames, p.samples, d);
    benchmark::DoNotOptimize(u.v.data());
  }
}
BENCHMARK(BM_SegmentReference)->Args({100000, 10})->Unit(benchmark::kMillisecond);

// Generalizing a learned pick-and-place behavior of 10^4 samples to a scene with moved objects
// (matching, frames, mapping to world, blending, retiming), with the default progress transfers
// and with the paper's transfer frame.
void RunGeneralize(benchmark::State& state, TransferRepresentation transfer) {
  DemoTask task = DefaultDemoTasks()[2];  // pick_blue, spiral transfer
  DemoParams params;
  params.sample_period_s = 0.01 * 1313.0 / static_cast<double>(state.range(0));  // ~n samples
  const Trajectory demo = GenerateDemo(task, params, 5);
  const Behavior b = LearnBehavior(demo, task.scene, "pick_blue", transfer);
  const Scene moved = ShiftObject(ShiftObject(task.scene, "box_blue", {0.05, -0.1, 0.0}, 0.7),
                                  "bin_blue", {-0.05, 0.05, 0.0}, -0.4);
  for (auto _ : state) {
    Trajectory t = Generalize(b, moved);
    benchmark::DoNotOptimize(t.samples.data());
  }
  state.counters["samples"] = static_cast<double>(demo.size());
}
void BM_Generalize(benchmark::State& state) {
  RunGeneralize(state, TransferRepresentation::kProgress);
}
void BM_GeneralizePaper(benchmark::State& state) {
  RunGeneralize(state, TransferRepresentation::kPaper);
}
BENCHMARK(BM_Generalize)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeneralizePaper)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
