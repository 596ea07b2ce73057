// `robosched plot gantt` and `plot sweep` through the built executable: the PNG itself (signature,
// pixel size) and the bars the script drew, read back from its --data output and checked
// against the trace and the results they were drawn from.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace robosched {
namespace {

namespace fs = std::filesystem;

int Cli(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(ROBOSCHED_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool HaveMatplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
}

/// Rows of a CSV without quoted fields (the script's data and the trace's first columns).
std::vector<std::vector<std::string>> Rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(testing::ReadText(p));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

struct Png {
  bool signature = false;
  std::uint32_t width = 0, height = 0;
};

Png ReadPng(const fs::path& p) {
  const std::string bytes = testing::ReadText(p);
  Png png;
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 24) return png;
  png.signature = bytes.compare(0, 8, std::string(reinterpret_cast<const char*>(kSig), 8)) == 0 &&
                  bytes.compare(12, 4, "IHDR") == 0;
  auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  png.width = be32(16);
  png.height = be32(20);
  return png;
}

TEST(PlotCli, GanttDrawsEveryPieceOfTheSchedule) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  testing::TempDir tmp;
  const fs::path trace = tmp.path() / "trace.csv", png = tmp.path() / "g.png",
                 data = tmp.path() / "bars.csv", log = tmp.path() / "log.txt";
  const std::string scenario =
      (testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string();
  ASSERT_EQ(Cli("run " + scenario + " --scheduler rr --quantum 40 --trace " + trace.string(), log),
            0)
      << testing::ReadText(log);
  ASSERT_EQ(
      Cli("plot gantt " + trace.string() + " -o " + png.string() + " --data " + data.string(), log),
      0)
      << testing::ReadText(log);

  // What the trace says should be drawn.
  std::map<std::string, int> events;
  std::set<std::string> processes;
  for (const auto& r : Rows(trace)) {
    ASSERT_GE(r.size(), 4u);
    ++events[r[3]];
    if (!r[1].empty()) processes.insert(r[1]);
  }
  std::map<std::string, int> drawn;
  std::set<std::string> rows_drawn;
  for (const auto& r : Rows(data)) {
    ASSERT_EQ(r.size(), 4u);
    ++drawn[r[0]];
    rows_drawn.insert(r[1]);
    EXPECT_LE(std::stod(r[2]), std::stod(r[3])) << r[0] << " of " << r[1];
  }
  EXPECT_EQ(drawn["task"], events["transition_start"] + events["resume"]);
  EXPECT_EQ(drawn["created"], events["created"]);
  EXPECT_EQ(drawn["deploy"], events["deploy"]);
  EXPECT_EQ(drawn["regrasp"], events["regrasp"]);
  EXPECT_EQ(drawn["restore"], events["restore"]);
  EXPECT_GT(drawn["deploy"], 0);  // RR(40) on Setting 1 preempts holding objects
  EXPECT_GT(drawn["ready"], 0);
  EXPECT_EQ(rows_drawn, processes);

  const Png p = ReadPng(png);
  EXPECT_TRUE(p.signature);
  // 12 x (0.5 per process + 2) inches at 120 dpi.
  EXPECT_EQ(p.width, 1440u);
  EXPECT_EQ(p.height, static_cast<std::uint32_t>((0.5 * processes.size() + 2) * 120));
}

TEST(PlotCli, SweepDrawsOneLinePerGroup) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  testing::TempDir tmp;
  const fs::path results = tmp.path() / "results.csv", png = tmp.path() / "s.png",
                 data = tmp.path() / "points.csv", log = tmp.path() / "log.txt";
  // Scheduler, quantum and total_s columns are all the plot reads.
  {
    std::ofstream out(results);
    out << "point,scheduler,quantum_s,outcome,total_s\n"
           "0,sjf,,completed,100\n1,sjf,,completed,110\n"
           "2,rr,20,completed,200\n3,rr,20,completed,220\n"
           "4,rr,40,completed,150\n5,rr,40,completed,170\n6,rr,40,stuck,999\n";
  }
  ASSERT_EQ(Cli("plot sweep " + results.string() + " --x quantum_s --y total_s --by scheduler -o " +
                    png.string() + " --data " + data.string(),
                log),
            0)
      << testing::ReadText(log);
  const auto rows = Rows(data);
  ASSERT_EQ(rows.size(), 3u);  // rr at 20 and 40, sjf flat
  std::map<std::string, double> mean;
  for (const auto& r : rows) mean[r[0] + "@" + r[1]] = std::stod(r[2]);
  EXPECT_DOUBLE_EQ(mean["rr@20"], 210.0);
  EXPECT_DOUBLE_EQ(mean["rr@40"], 160.0);  // the stuck run is not counted
  EXPECT_DOUBLE_EQ(mean["sjf@"], 105.0);
  const Png p = ReadPng(png);
  EXPECT_TRUE(p.signature);
  EXPECT_EQ(p.width, 960u);
  EXPECT_EQ(p.height, 600u);

  EXPECT_NE(Cli("plot sweep " + results.string() + " --y no_such_column -o " + png.string(), log),
            0);
  EXPECT_NE(testing::ReadText(log).find("no column 'no_such_column'"), std::string::npos)
      << testing::ReadText(log);
}

}  // namespace
}  // namespace robosched
