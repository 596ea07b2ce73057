// robosched::sweep on its own: a program that includes only <robosched/sweep/...> and links
// only robosched::sweep loads a sweep, runs it into its own sink, writes and summarizes
// results.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "robosched/sweep/results.hpp"
#include "robosched/sweep/runner.hpp"
#include "robosched/sweep/summary.hpp"
#include "robosched/sweep/sweep.hpp"

namespace robosched::sweep {
namespace {

namespace fs = std::filesystem;

/// Keeps every committed row in memory.
class MemorySink final : public ResultSink {
 public:
  void Add(const std::string& row) override { pending_ += row; }
  void Commit() override {
    rows += pending_;
    pending_.clear();
    ++commits;
  }
  std::string rows;
  int commits = 0;

 private:
  std::string pending_;
};

TEST(SweepLibrary, RunsSweepsIntoAnySinkAndSummarizes) {
  const fs::path dir = fs::temp_directory_path() /
                       fmt::format("robosched_sweep_lib_{}", static_cast<long>(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "s.yaml";
  std::ofstream(file) << "name: lib\nbase: " << ROBOSCHED_SOURCE_DIR
                      << "/experiments/sweeps/base/paper_jobs.yaml\n"
                      << "axes: {scheduler: [sjf, rr], quantum_s: [20], seeds: {count: 3}}\n";
  const auto sweep = Sweep::Load(file.string());
  ASSERT_EQ(sweep->size(), 6u);  // sjf (no quantum) and rr/20, 3 seeds each

  MemorySink sink;
  RunOptions opt;
  opt.jobs = 2;
  opt.selection = {0, sweep->size(), 0, 1};
  opt.progress = false;
  opt.commit_rows = 2;
  MpiSession mpi;  // not started by an MPI launcher: one process
  EXPECT_FALSE(mpi.active());
  EXPECT_EQ(RunSweep(*sweep, opt, &sink, mpi).points, 6u);
  std::string expected;
  for (std::uint64_t i = 0; i < sweep->size(); ++i) expected += sweep->RunRow(i);
  EXPECT_EQ(sink.rows, expected);
  EXPECT_GE(sink.commits, 3);

  // The same rows through a results file, checked and summarized by the library.
  const std::string csv = (dir / "r.csv").string();
  std::vector<std::uint64_t> done;
  {
    auto out = OpenResults(csv, IdentityOf(*sweep), OpenMode::kNew, &done);
    out->Add(expected);
  }
  EXPECT_THROW(OpenResults(csv, {sweep->id(), sweep->name(), "", ""}, OpenMode::kNew, &done),
               std::runtime_error);
  std::uint64_t rows = 0;
  ReadResults(
      csv, "", [](const std::vector<std::string>& h) { EXPECT_EQ(h.size(), Columns().size()); },
      [&](const std::vector<std::string>& f, const std::string& where) {
        CheckRow(f, where);
        EXPECT_EQ(where, fmt::format("{}:{}", csv, rows + 2));
        ++rows;
      });
  EXPECT_EQ(rows, 6u);
  SummaryOptions so;
  so.by = {"scheduler"};
  so.metrics = {"total_s"};
  so.format = "csv";
  const std::string summary = Summarize(csv, so);
  EXPECT_EQ(summary.substr(0, summary.find('\n')),
            "scheduler,n,failed,total_s_mean,total_s_sd,total_s_ci95_lo,total_s_ci95_hi");
  EXPECT_NE(summary.find("\nsjf,3,0,"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\nrr,3,0,"), std::string::npos) << summary;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace robosched::sweep
