#pragma once
/// @file results.hpp
/// Sweep results on disk: CSV (appended and flushed per batch) or SQLite (one transaction per
/// batch), resuming after a crash, reading them back and merging shard outputs.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace robosched::sweep {

class Sweep;
struct Column;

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
  /// The CSV header of the sweep's rows (Sweep::csv_header()); empty: CsvHeader(), the
  /// columns of a sweep that names no option axis.
  std::string header;
};

/// The identity of `sweep`, its header included.
SweepIdentity IdentityOf(const Sweep& sweep);

/// How OpenResults treats results already at its path.
enum class OpenMode {
  kNew,        ///< Refuse an existing CSV file, and SQLite rows of this sweep's selected points.
  kResume,     ///< Keep the rows there; the points already done are returned.
  kOverwrite,  ///< CSV: start the file afresh; SQLite: delete this sweep's selected points first.
};

/// Opens `path` for writing the results of `sweep`; `selected` says which points this run
/// writes (empty: every point). kResume returns the points already there (for this sweep) in
/// `done`, sorted, and drops a partial last CSV line. An SQLite database keeps other sweeps'
/// rows in every mode, and the points of this sweep that are not selected (returned in `done`,
/// so that they are not written twice). kNew refuses, with "use --resume to continue or
/// --force to overwrite", an existing CSV file or selected points already in the database.
/// Throws std::runtime_error on I/O errors, a refusal or a CSV header that does not match.
std::unique_ptr<ResultSink> OpenResults(const std::string& path, const SweepIdentity& sweep,
                                        OpenMode mode, std::vector<std::uint64_t>* done,
                                        const std::function<bool(std::uint64_t)>& selected = {});

/// Reads a results file: `on_header` gets the column names, then `on_row` every row's fields
/// (SQL NULL as "") and where it is ("FILE:LINE" for CSV, "FILE: row N" for SQLite). SQLite
/// results carry a leading "sweep" column; `sweep_filter` (if not empty) keeps that sweep's
/// rows only. Rows come in point order (SQLite: sweep, point). A CSV row with another number of
/// fields than the header is an error (std::runtime_error naming file and line).
void ReadResults(
    const std::string& path, const std::string& sweep_filter,
    const std::function<void(const std::vector<std::string>&)>& on_header,
    const std::function<void(const std::vector<std::string>&, const std::string&)>& on_row);
/// The same without the rows' places.
void ReadResults(const std::string& path, const std::string& sweep_filter,
                 const std::function<void(const std::vector<std::string>&)>& on_header,
                 const std::function<void(const std::vector<std::string>&)>& on_row);

/// Checks a results row against Columns(): the number of fields, and that INTEGER columns hold
/// an integer and REAL columns a number (or are empty). Throws std::runtime_error starting
/// with `where` and naming the column and what was expected.
void CheckRow(const std::vector<std::string>& fields, const std::string& where);
/// The same against `columns` (e.g. those of a sweep with option axes).
void CheckRow(const std::vector<std::string>& fields, const std::string& where,
              const std::vector<Column>& columns);

/// Joins shard outputs into `output`, rows ordered by point: for CSV the same bytes as one run
/// of the whole sweep. All inputs must have `output`'s format and the same header (the columns
/// of sweep results, with the option columns their sweep names); a point
/// present twice, a partial line, a header mismatch or a row that fails CheckRow is an error
/// (std::runtime_error). An existing `output` is refused unless `overwrite`. Returns the number
/// of rows written.
std::uint64_t MergeResults(const std::vector<std::string>& inputs, const std::string& output,
                           bool overwrite = false);

}  // namespace robosched::sweep
