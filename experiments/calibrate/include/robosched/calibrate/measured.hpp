#pragma once
/// @file measured.hpp
/// Measured whole runs (docs/calibration.md): a CSV with the columns
/// setting,scheduler,quantum_s,total_s,wait_s,per_process_s,switches (setting and scheduler
/// required, any subset of the measured ones; an empty field is a value not measured).

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace robosched::calibrate {

/// The measured quantities of a run, in column order.
enum class Metric { kTotal, kWait, kPerProcess, kSwitches };
inline constexpr std::array<Metric, 4> kMetrics = {Metric::kTotal, Metric::kWait,
                                                   Metric::kPerProcess, Metric::kSwitches};
/// The column name of a metric (total_s, wait_s, per_process_s, switches).
const char* ColumnName(Metric m);

/// One measured run: which scenario (setting, 1-based), which scheduler, what was measured.
struct MeasuredRun {
  int setting = 1;
  std::string scheduler;  ///< A policy name of `robosched run --scheduler` (ps, sjf, rr, ...).
  double quantum_s = 0;   ///< rr only.
  std::array<std::optional<double>, 4> values;  ///< By Metric; nullopt: not measured.
  int line = 0;                                 ///< Line in the CSV (for messages).
  /// "setting 1 rr(20)": the run in messages and reports.
  std::string Label() const;
};

struct MeasuredRuns {
  std::string source;  ///< File (for messages).
  std::vector<MeasuredRun> runs;
  std::vector<Metric> columns;  ///< The measured columns the file has, in kMetrics order.
};

/// Parses measured runs; `source` names the text in errors. Throws InputError
/// ("FILE:LINE: field 'NAME': expected ..., got ...") for an unknown or missing column, an
/// unknown scheduler, a value that is not a finite number >= 0 (times > 0), a quantum that does
/// not fit the scheduler, and a run given twice.
MeasuredRuns ParseMeasuredRuns(const std::string& text, const std::string& source);
/// Reads and parses a measured-runs file.
MeasuredRuns ReadMeasuredRuns(const std::string& path);

}  // namespace robosched::calibrate
