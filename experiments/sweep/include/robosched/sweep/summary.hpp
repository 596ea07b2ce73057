#pragma once
/// @file summary.hpp
/// Summaries of sweep results: per group of rows (e.g. by scheduler and quantum), the mean,
/// sample standard deviation and 95 % confidence interval of the mean of each metric, over
/// the group's seeds (and every axis not named in the grouping).

#include <string>
#include <vector>

namespace robosched::sweep {

/// What to summarize.
struct SummaryOptions {
  std::vector<std::string> by;       ///< Grouping columns ("quantum" = quantum_s, ...).
  std::vector<std::string> metrics;  ///< Empty: total_s, mean_flow_s, mean_wait_s,
                                     ///< context_switches.
  std::string sweep;                 ///< SQLite: only this sweep id (empty: every row).
  std::string format = "text";       ///< text or csv.
};

/// Two-sided 95 % Student t quantile t_{0.975, df} (df >= 1): a table up to 30, then the
/// Cornish-Fisher expansion (error below 1e-4).
double StudentT975(int df);

/// Reads `path` (CSV or SQLite results) in one streaming pass and renders the summary. Groups
/// appear in the order of their first row. Only completed runs enter the statistics; the
/// `failed` column counts the others. Throws std::runtime_error for unknown columns, a row
/// whose field count differs from the header's, and a metric of a completed run that is not a
/// finite number (naming file, line and column).
std::string Summarize(const std::string& path, const SummaryOptions& options);

}  // namespace robosched::sweep
