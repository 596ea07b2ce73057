#pragma once
/// @file paper_table.hpp
/// The paper's Section 4 experiment: both settings under PS, SJF and RR(20..160).

#include <functional>
#include <string>
#include <vector>

#include "robosched/sim/simulator.hpp"

namespace robosched::experiments {

/// One row of the table: our result beside the paper's.
struct TableRow {
  int setting = 1;
  std::string scheduler;     ///< "PS", "SJF", "RR(20)", ...
  double flow_s = 0;         ///< Our mean flow time (turnaround).
  double per_process_s = 0;  ///< Our total time / number of processes (the paper's column).
  double wait_s = 0;
  double total_s = 0;
  int switches = 0;
  double paper_flow_s = 0, paper_wait_s = 0, paper_total_s = 0;
  int paper_switches = 0;
  RunOutcome outcome = RunOutcome::kCompleted;
};

/// Scheduler settings of the table in row order: name and quantum.
struct TableScheduler {
  std::string label, policy;
  double quantum_s;
};
const std::vector<TableScheduler>& TableSchedulers();

/// Runs the experiment with the two scenarios (Setting 1, Setting 2). `on_run`, when given, is
/// called after each run with the runs done and the runs of the table (progress).
std::vector<TableRow> RunPaperTable(
    const Scenario& setting1, const Scenario& setting2, const SimOptions& options = {},
    const std::function<void(std::size_t done, std::size_t total)>& on_run = {});

/// CSV with the documented header.
std::string TableCsv(const std::vector<TableRow>& rows);
/// Aligned text for people, with TableSummary under it.
std::string TableText(const std::vector<TableRow>& rows);

/// How far our table is from the paper's: |ours/paper - 1| over the timing cells (per-process,
/// wait and total of every row: 42 for the whole table) and ours/paper - 1 of the switch counts.
struct TableDeviation {
  std::size_t cells = 0;
  double median = 0, worst = 0;
  std::string worst_cell;        ///< "E1 RR(20) wait".
  std::vector<double> switches;  ///< Per row.
};
TableDeviation CompareWithPaper(const std::vector<TableRow>& rows);
/// The median and worst timing deviation and the switch-count deviations, as text lines.
std::string TableSummary(const std::vector<TableRow>& rows);

}  // namespace robosched::experiments
