#include "paper_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "robosched/common/csv_writer.hpp"

namespace robosched::experiments {
namespace {
struct PaperCell {
  double flow, wait, total;
  int switches;
};
// Groth & Henrich, Sec. 4: setting, then PS, SJF, RR(20), RR(40), RR(60), RR(80), RR(160).
const PaperCell kPaper[2][7] = {
    {{238.2, 152.0, 1429.0, 5},
     {211.8, 109.3, 1271.0, 5},
     {360.7, 44.4, 2164.2, 32},
     {304.3, 82.2, 1825.9, 15},
     {284.4, 122.1, 1706.5, 11},
     {268.0, 160.9, 1608.2, 9},
     {261.4, 179.9, 1568.4, 5}},
    {{239.8, 87.3, 1438.7, 7},
     {198.8, 91.1, 1192.7, 5},
     {319.3, 17.7, 1916.0, 29},
     {257.6, 24.4, 1545.8, 16},
     {235.8, 57.8, 1415.1, 12},
     {223.6, 89.5, 1341.4, 10},
     {178.8, 106.2, 1072.9, 5}},
};
}  // namespace

const std::vector<TableScheduler>& TableSchedulers() {
  static const std::vector<TableScheduler> kRows = {
      {"PS", "ps", 0},      {"SJF", "sjf", 0},    {"RR(20)", "rr", 20},  {"RR(40)", "rr", 40},
      {"RR(60)", "rr", 60}, {"RR(80)", "rr", 80}, {"RR(160)", "rr", 160}};
  return kRows;
}

std::vector<TableRow> RunPaperTable(
    const Scenario& setting1, const Scenario& setting2, const SimOptions& options,
    const std::function<void(std::size_t done, std::size_t total)>& on_run) {
  std::vector<TableRow> rows;
  const Scenario* settings[2] = {&setting1, &setting2};
  for (int s = 0; s < 2; ++s) {
    for (std::size_t i = 0; i < TableSchedulers().size(); ++i) {
      const auto& ts = TableSchedulers()[i];
      const auto policy = MakePolicy(ts.policy, ts.quantum_s);
      const RunResult r = Simulate(*settings[s], *policy, options);
      TableRow row;
      row.setting = s + 1;
      row.scheduler = ts.label;
      row.flow_s = r.mean_flow_s();
      row.per_process_s =
          r.processes.empty() ? 0.0 : r.total.seconds() / static_cast<double>(r.processes.size());
      row.wait_s = r.mean_wait_s();
      row.total_s = r.total.seconds();
      row.switches = r.context_switches();
      row.outcome = r.outcome;
      const PaperCell& p = kPaper[s][i];
      row.paper_flow_s = p.flow;
      row.paper_wait_s = p.wait;
      row.paper_total_s = p.total;
      row.paper_switches = p.switches;
      rows.push_back(row);
      if (on_run) on_run(rows.size(), 2 * TableSchedulers().size());
    }
  }
  return rows;
}

std::string TableCsv(const std::vector<TableRow>& rows) {
  CsvWriter csv;
  csv.Row({"setting", "scheduler", "flow_s", "per_process_s", "wait_s", "total_s", "switches",
           "paper_flow_s", "paper_wait_s", "paper_total_s", "paper_switches"});
  for (const auto& r : rows) {
    csv.Field(r.setting).Field(r.scheduler);
    csv.Fixed(r.flow_s, 1).Fixed(r.per_process_s, 1).Fixed(r.wait_s, 1).Fixed(r.total_s, 1);
    csv.Field(r.switches);
    csv.Fixed(r.paper_flow_s, 1).Fixed(r.paper_wait_s, 1).Fixed(r.paper_total_s, 1);
    csv.Field(r.paper_switches).EndRow();
  }
  return csv.Take();
}

std::string TableText(const std::vector<TableRow>& rows) {
  std::string out;
  out +=
      "Groth & Henrich, Sec. 4: three pick-and-place behaviors, six processes. Times in seconds.\n";
  out +=
      "per-process = total / processes (the paper's t_flow column); flow = true mean "
      "turnaround.\n\n";
  out += fmt::format("{:>2} {:<8} | {:>9} {:>8} {:>8} {:>8} {:>4} | {:>8} {:>8} {:>8} {:>4}\n", "E",
                     "sched", "per-proc", "flow", "wait", "total", "n_sw", "paper", "wait", "total",
                     "n_sw");
  out += std::string(96, '-') + "\n";
  for (const auto& r : rows) {
    out += fmt::format(
        "{:>2} {:<8} | {:>9.1f} {:>8.1f} {:>8.1f} {:>8.1f} {:>4} | {:>8.1f} {:>8.1f} {:>8.1f} "
        "{:>4}{}\n",
        r.setting, r.scheduler, r.per_process_s, r.flow_s, r.wait_s, r.total_s, r.switches,
        r.paper_flow_s, r.paper_wait_s, r.paper_total_s, r.paper_switches,
        r.outcome == RunOutcome::kCompleted ? "" : "  (did not finish)");
  }
  out += '\n';
  out += TableSummary(rows);
  return out;
}

TableDeviation CompareWithPaper(const std::vector<TableRow>& rows) {
  TableDeviation d;
  std::vector<double> devs;
  for (const auto& r : rows) {
    const std::pair<double, double> cells[] = {{r.per_process_s, r.paper_flow_s},
                                               {r.wait_s, r.paper_wait_s},
                                               {r.total_s, r.paper_total_s}};
    const char* names[] = {"per-process", "wait", "total"};
    for (std::size_t i = 0; i < 3; ++i) {
      const double dev = std::abs(cells[i].first / cells[i].second - 1.0);
      devs.push_back(dev);
      if (dev > d.worst) {
        d.worst = dev;
        d.worst_cell = fmt::format("E{} {} {}", r.setting, r.scheduler, names[i]);
      }
    }
    d.switches.push_back(static_cast<double>(r.switches) / r.paper_switches - 1.0);
  }
  d.cells = devs.size();
  if (!devs.empty()) {
    std::sort(devs.begin(), devs.end());
    const std::size_t n = devs.size();
    d.median = n % 2 == 1 ? devs[n / 2] : 0.5 * (devs[n / 2 - 1] + devs[n / 2]);
  }
  return d;
}

std::string TableSummary(const std::vector<TableRow>& rows) {
  const TableDeviation d = CompareWithPaper(rows);
  std::string out = fmt::format(
      "|ours/paper - 1| over the {} timing cells (per-process, wait, total): median {:.3f}, "
      "worst {:.3f} ({})\n",
      d.cells, d.median, d.worst, d.worst_cell);
  out += "switch counts, ours/paper - 1:";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out += fmt::format(" E{} {} {:+.2f}", rows[i].setting, rows[i].scheduler, d.switches[i]);
    out += i + 1 < rows.size() ? ',' : '\n';
  }
  return out;
}

}  // namespace robosched::experiments
