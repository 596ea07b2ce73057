// Benchmarks of refusing hostile input: how long a bad file takes to be turned away (it must be
// well under a second however large it is), against the time to parse a good one.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "robosched/behaviors/yaml_fields.hpp"
#include "robosched/planning/robot_model.hpp"
#include "robosched/sim/scenario.hpp"

namespace robosched {
namespace {

namespace fs = std::filesystem;

const std::string kJobs = "jobs:\n  - {id: A, burst_s: 4}\nscheduler: ";

/// A scenario text whose fourth line holds `bytes` characters.
std::string LongLineScenario(std::size_t bytes) { return kJobs + std::string(bytes, 's') + "\n"; }

// A 50 MB line in scenario text already in memory: refused by the line scan.
void BM_RefuseLongLineText(benchmark::State& state) {
  const std::string text = LongLineScenario(50 * 1024 * 1024);
  for (auto _ : state) {
    try {
      ParseScenario(text, "long.yaml", ".");
    } catch (const InputError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_RefuseLongLineText)->Unit(benchmark::kMillisecond);

// A 50 MB line in a scenario file: refused from the file's size (16 MiB limit); a 10 MB line
// (under the size limit) is refused at its line while the file is read.
void BM_RefuseLongLineFile(benchmark::State& state) {
  const auto path = fs::temp_directory_path() /
                    ("robosched_bench_long_" + std::to_string(state.range(0)) + ".yaml");
  {
    std::ofstream(path, std::ios::binary)
        << LongLineScenario(static_cast<std::size_t>(state.range(0)));
  }
  for (auto _ : state) {
    try {
      LoadScenario(path.string());
    } catch (const InputError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
  fs::remove(path);
}
BENCHMARK(BM_RefuseLongLineFile)
    ->Arg(10 * 1024 * 1024)
    ->Arg(50 * 1024 * 1024)
    ->Unit(benchmark::kMillisecond);

// A URDF with N nested unknown elements: refused by the depth scan before TinyXML or urdfdom.
void BM_RefuseDeepUrdf(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  std::string xml = "<robot name=\"r\">\n<link name=\"base\">\n";
  for (int i = 0; i < depth; ++i) xml += "<x>";
  for (int i = 0; i < depth; ++i) xml += "</x>";
  xml += "\n</link>\n</robot>\n";
  for (auto _ : state) {
    try {
      planning::RobotModel::ParseUrdf(xml, "deep.urdf", ".");
    } catch (const planning::RobotModelError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
}
BENCHMARK(BM_RefuseDeepUrdf)->Arg(20'000)->Arg(100'000)->Unit(benchmark::kMicrosecond);

// The duplicate-key walk on a real behavior file (the price every YAML file pays).
void BM_LoadBehaviorYaml(benchmark::State& state) {
  std::ifstream in(std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/behaviors/pick_red.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (auto _ : state) benchmark::DoNotOptimize(yaml::LoadText(text, "pick_red.yaml"));
}
BENCHMARK(BM_LoadBehaviorYaml)->Unit(benchmark::kMicrosecond);

// The same file through yaml-cpp alone: the difference is the price of the checks.
void BM_ParseBehaviorYamlOnly(benchmark::State& state) {
  std::ifstream in(std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/behaviors/pick_red.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (auto _ : state) benchmark::DoNotOptimize(YAML::Load(text));
}
BENCHMARK(BM_ParseBehaviorYamlOnly)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace robosched

BENCHMARK_MAIN();
