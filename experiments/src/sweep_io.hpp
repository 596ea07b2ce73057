#pragma once
/// @file sweep_io.hpp
/// Sweep results on disk: CSV (appended and flushed per batch) or SQLite (one transaction per
/// batch), resuming after a crash, reading them back and merging shard outputs.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace robosched::sweep {

/// Results format, chosen by the file name: ".csv" or ".sqlite".
enum class ResultFormat { kCsv, kSqlite };

/// The format of `path`; throws std::runtime_error for any other ending.
ResultFormat FormatOf(const std::string& path);

/// Where rows go, in point order. Rows are buffered until Commit, which makes them durable
/// (CSV: written and fdatasync'ed; SQLite: one committed transaction).
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  /// Queues `row` (a CSV line with its newline, fields in Columns() order).
  virtual void Add(const std::string& row) = 0;
  /// Makes every queued row durable.
  virtual void Commit() = 0;
};

/// A sink that drops rows (benchmarks).
class NullSink final : public ResultSink {
 public:
  void Add(const std::string&) override {}
  void Commit() override {}
};

/// What is known of the sweep that writes results.
struct SweepIdentity {
  std::string id;    ///< Sweep::id().
  std::string name;  ///< Sweep::name().
  std::string text;  ///< The sweep file's text.
};

/// Opens `path` for writing the results of `sweep`. With `resume`, the points already there
/// (for this sweep) are returned in `done`, sorted; a partial last CSV line is dropped. Without
/// it, a CSV file is started afresh, and an SQLite database is appended to (other sweeps' rows
/// stay; the points of this sweep already there are returned in `done` so that the caller can
/// refuse to write them twice). Throws std::runtime_error on I/O errors or a CSV header that
/// does not match.
std::unique_ptr<ResultSink> OpenResults(const std::string& path, const SweepIdentity& sweep,
                                        bool resume, std::vector<std::uint64_t>* done);

/// Reads a results file: `on_header` gets the column names, then `on_row` every row's fields
/// (SQL NULL as ""). SQLite results carry a leading "sweep" column; `sweep_filter` (if not
/// empty) keeps that sweep's rows only. Rows come in point order (SQLite: sweep, point).
void ReadResults(const std::string& path, const std::string& sweep_filter,
                 const std::function<void(const std::vector<std::string>&)>& on_header,
                 const std::function<void(const std::vector<std::string>&)>& on_row);

/// Joins shard outputs into `output`, rows ordered by point: for CSV the same bytes as one run
/// of the whole sweep. All inputs must have `output`'s format and the same header; a point
/// present twice, a partial line or a header mismatch is an error (std::runtime_error).
/// Returns the number of rows written.
std::uint64_t MergeResults(const std::vector<std::string>& inputs, const std::string& output);

/// Splits a CSV line (without its newline) at commas; results never quote fields.
std::vector<std::string> SplitCsv(const std::string& line);

}  // namespace robosched::sweep
