// Every report kind with names that need escaping or quoting (a comma, a double quote, a line
// break): the JSON parses back to the names, every CSV row has its header's columns and reads
// back to the names, and sweep results with such a field survive merge, read and summarize.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "robosched/behaviors/learning/generalization.hpp"
#include "robosched/common/csv_writer.hpp"
#include "robosched/common/json_writer.hpp"
#include "robosched/sim/validation.hpp"
#include "robosched/sweep/results.hpp"
#include "robosched/sweep/summary.hpp"
#include "robosched/sweep/sweep.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::ReadText;
using testing::TempDir;

const std::string kName = "pick \"red\", left";  // a comma and quotes

/// The records of CSV text, each split into its fields.
std::vector<std::vector<std::string>> Records(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::vector<std::string>> out;
  std::string record;
  bool complete = false;
  while (ReadCsvRecord(in, record, &complete)) {
    EXPECT_TRUE(complete) << "partial last record: " << record;
    out.push_back(SplitCsvRecord(record));
  }
  return out;
}

/// Every record has the header's number of fields.
void ExpectRectangular(const std::vector<std::vector<std::string>>& rows, const std::string& what) {
  ASSERT_FALSE(rows.empty()) << what;
  for (std::size_t i = 1; i < rows.size(); ++i)
    EXPECT_EQ(rows[i].size(), rows[0].size()) << what << " record " << i;
}

std::pair<std::string, int> RunCli(const std::string& args) {
  return testing::RunCommand(std::string("'") + ROBOSCHED_CLI + "' " + args + " 2>&1");
}

TEST(ReportRoundTrip, RunJsonCsvAndTraceOfAJobNamedWithACommaAndQuotes) {
  TempDir dir;
  const std::string scenario =
      dir.Write("s.yaml",
                "name: quoting\n"
                "jobs:\n"
                "  - {id: 'pick \"red\", left', arrival_s: 0, burst_s: 3}\n"
                "  - {id: plain, arrival_s: 1, burst_s: 2}\n"
                "scheduler: rr\n"
                "quantum_s: 2\n");
  const std::string trace = (dir.path() / "t.csv").string();
  const auto [json, json_rc] =
      RunCli("run '" + scenario + "' --format json --trace '" + trace + "'");
  ASSERT_EQ(json_rc, 0) << json;
  const Json doc = Json::parse(json);
  ASSERT_EQ(doc["processes"].size(), 2u);
  EXPECT_EQ(doc["processes"][0]["behavior"], kName);
  EXPECT_EQ(doc["processes"][0]["process"], kName + "#1");
  EXPECT_EQ(doc["total_s"].get<double>(), 5.0);

  const auto [csv, csv_rc] = RunCli("run '" + scenario + "' --format csv");
  ASSERT_EQ(csv_rc, 0) << csv;
  const auto rows = Records(csv);
  ExpectRectangular(rows, "run --format csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][0], kName + "#1");
  EXPECT_EQ(rows[1][1], kName);
  EXPECT_EQ(rows[2][1], "plain");

  const auto events = Records(ReadText(trace));
  ExpectRectangular(events, "trace");
  int named = 0;
  for (const auto& e : events) named += e[2] == kName ? 1 : 0;
  EXPECT_GT(named, 2);  // created, active, ... terminated
}

TEST(ReportRoundTrip, TraceQuotesLineBreaksInDetails) {
  TraceEvent e;
  e.time = SimTime::Seconds(1.5);
  e.process = kName + "#1";
  e.behavior = kName;
  e.event = "failed";
  e.detail = "line one\nline \"two\", end";
  const auto rows = Records(TraceToCsv({e, e}));
  ExpectRectangular(rows, "trace");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2],
            (std::vector<std::string>{"1.500000000", e.process, e.behavior, e.event, e.detail}));
}

TEST(ReportRoundTrip, ValidationReportAndJointTrajectory) {
  ValidationReport r;
  r.joint_names = {"joint, one", "j\"2\""};
  MotionCheck m;
  m.process = kName + "#1";
  m.status = MotionStatus::kFailed;
  m.collision = CollisionFinding{0.5, "link \"7\"", "table\\top", 0.001};
  m.reason = "collides\twith the table";
  m.trajectory.t = {0.0, 1.0};
  m.trajectory.q = {Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2)};
  r.motions.push_back(m);
  r.failed = 1;
  r.failed_processes.emplace_back(m.process, "failure \"x\"\nnext");
  const Json doc = Json::parse(ValidationReportJson(r));
  EXPECT_FALSE(doc["passed"].get<bool>());
  EXPECT_EQ(doc["joints"][0], "joint, one");
  EXPECT_EQ(doc["motions"][0]["process"], m.process);
  EXPECT_EQ(doc["motions"][0]["collision"]["bodies"][0], "link \"7\"");
  EXPECT_EQ(doc["motions"][0]["collision"]["bodies"][1], "table\\top");
  EXPECT_EQ(doc["motions"][0]["reason"], m.reason);
  EXPECT_EQ(doc["failed_processes"][0]["failure"], "failure \"x\"\nnext");

  const auto rows = Records(JointTrajectoryCsv(r));
  ExpectRectangular(rows, "joint trajectory");
  EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "joint, one", "j\"2\""}));
  EXPECT_EQ(rows[2], (std::vector<std::string>{"1.000000", "1.000000000", "1.000000000"}));
}

TEST(ReportRoundTrip, QualityReport) {
  learning::QualityReport q;
  learning::SegmentQuality s;
  s.frame = "object " + kName;
  s.stretch = std::numeric_limits<double>::quiet_NaN();  // no JSON number: null
  q.segments.push_back(s);
  q.warnings.push_back("segment 0 (" + kName + "): far\nfrom the demonstration");
  const std::string text = learning::QualityReportJson(q);
  const Json doc = Json::parse(text);
  EXPECT_EQ(doc["segments"][0]["frame"], s.frame);
  EXPECT_TRUE(doc["segments"][0]["stretch"].is_null());
  EXPECT_EQ(doc["warnings"][0], q.warnings[0]);
}

TEST(ReportRoundTrip, SweepResultsWithAQuotedSchedulerMergeReadAndSummarize) {
  TempDir dir;
  RunResult run;
  run.scheduler = kName;
  sweep::PointParams p;
  p.scheduler = kName;
  p.priorities = {1, 2};
  std::string a = sweep::CsvHeader(), b = sweep::CsvHeader();
  for (std::uint64_t i = 0; i < 4; ++i) {
    p.index = i;
    p.scheduler = i % 2 == 0 ? kName : "ps";
    (i < 2 ? a : b) += sweep::Sweep::Row(p, run);
  }
  const auto one = Records(sweep::Sweep::Row(p, run));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].size(), sweep::Columns().size());

  const std::string merged = (dir.path() / "all.csv").string();
  EXPECT_EQ(sweep::MergeResults({dir.Write("a.csv", a), dir.Write("b.csv", b)}, merged), 4u);
  std::vector<std::string> schedulers;
  sweep::ReadResults(
      merged, "", [](const std::vector<std::string>&) {},
      [&](const std::vector<std::string>& f) { schedulers.push_back(f.at(1)); });
  EXPECT_EQ(schedulers, (std::vector<std::string>{kName, "ps", kName, "ps"}));

  sweep::SummaryOptions opt;
  opt.by = {"scheduler"};
  opt.metrics = {"total_s"};
  opt.format = "csv";
  const auto summary = Records(sweep::Summarize(merged, opt));
  ExpectRectangular(summary, "summary");
  ASSERT_EQ(summary.size(), 3u);
  EXPECT_EQ(summary[1][0], kName);
  EXPECT_EQ(summary[1][1], "2");  // points 0 and 2
}

TEST(ReportRoundTrip, SweepResumeKeepsRecordsWithLineBreaksAndDropsAPartialOne) {
  TempDir dir;
  RunResult run;
  sweep::PointParams p;
  p.scheduler = "two\nlines, \"quoted\"";  // a record over two lines
  std::string text = sweep::CsvHeader();
  for (std::uint64_t i = 0; i < 3; ++i) {
    p.index = i;
    text += sweep::Sweep::Row(p, run);
  }
  const std::string complete = text;
  p.index = 3;
  const std::string cut = sweep::Sweep::Row(p, run);
  text += cut.substr(0, 20);  // the run died inside the quoted field of point 3
  const std::string path = dir.Write("r.csv", text);
  std::vector<std::uint64_t> done;
  {
    const auto sink = sweep::OpenResults(path, {}, sweep::OpenMode::kResume, &done);
    sink->Add(cut);
    sink->Commit();
  }
  EXPECT_EQ(done, (std::vector<std::uint64_t>{0, 1, 2}));
  EXPECT_EQ(ReadText(path), complete + cut);  // the partial record went, point 3 is whole
  std::vector<std::string> schedulers;
  sweep::ReadResults(
      path, "", [](const std::vector<std::string>&) {},
      [&](const std::vector<std::string>& f) { schedulers.push_back(f.at(1)); });
  EXPECT_EQ(schedulers, std::vector<std::string>(4, p.scheduler));
}

}  // namespace
}  // namespace robosched
