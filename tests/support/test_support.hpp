#pragma once
/// @file test_support.hpp
/// Helpers shared by the core tests: temporary files and small scenario builders. Random
/// numbers come from robosched::Random (robosched/common/random.hpp).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::testing {

/// The repository root (set by CMake).
inline std::filesystem::path SourceDir() { return std::filesystem::path(ROBOSCHED_SOURCE_DIR); }

/// A directory under the system temp dir, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "robosched_test";
    if (info != nullptr) name += std::string("_") + info->test_suite_name() + "_" + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    // The process id too: two checkouts testing on one machine must not share a directory.
    name += '_';
    name += std::to_string(::getpid());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// Writes `text` to `name` inside the directory and returns the full path.
  std::string Write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream out(p, std::ios::binary);
    out << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

/// How much wider a tolerance against wall-clock time may be in this run:
/// ROBOSCHED_TEST_TIMING_SLACK (a number >= 1; `./robosched sanitize` sets 3, since the
/// sanitizers slow every command a real-time run sends), else 1.
inline double TimingSlack() {
  const char* v = std::getenv("ROBOSCHED_TEST_TIMING_SLACK");
  if (v == nullptr) return 1.0;
  const double slack = std::strtod(v, nullptr);
  return slack >= 1.0 ? slack : 1.0;
}

/// Runs the shell command `command`; returns what it wrote on stdout and its exit status (-1
/// when it could not be started or did not exit normally).
inline std::pair<std::string, int> RunCommand(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return {"", -1};
  std::string out;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  const int status = pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Parses scenario text whose behavior files (if any) live in `base_dir`.
inline Scenario ScenarioFromText(const std::string& text, const std::string& base_dir = ".") {
  return ParseScenario(text, "test.yaml", base_dir);
}

/// Runs a scenario under its own scheduler setting.
inline RunResult RunScenario(const Scenario& sc, bool trace = false, bool invariants = true) {
  const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
  SimOptions opt;
  opt.record_trace = trace;
  opt.check_invariants = invariants;
  return Simulate(sc, *policy, opt);
}

/// The metrics of the process named `name`; fails the test when there is none.
inline const ProcessMetrics& ProcessNamed(const RunResult& r, const std::string& name) {
  for (const auto& p : r.processes) {
    if (p.process == name) return p;
  }
  ADD_FAILURE() << "no process named " << name;
  static const ProcessMetrics kNone;
  return kNone;
}

/// Expects `r` completed with one finished process per entry of `jobs` (each with a member
/// `job`, the job id: process "<job>#1") and calls check(metrics, entry) for each, under a
/// trace naming the job.
template <typename Job, typename Check>
void ForEachFinishedJob(const RunResult& r, const std::vector<Job>& jobs, Check check) {
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(r.processes.size(), jobs.size());
  for (const Job& e : jobs) {
    SCOPED_TRACE(e.job);
    const ProcessMetrics& m = ProcessNamed(r, std::string(e.job) + "#1");
    EXPECT_TRUE(m.finished);
    check(m, e);
  }
}

/// Seconds as a SimTime, for exact comparisons of integer-second textbook schedules.
inline SimTime S(double seconds) { return SimTime::Seconds(seconds); }

}  // namespace robosched::testing
