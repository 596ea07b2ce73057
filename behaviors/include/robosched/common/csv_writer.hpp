#pragma once
/// @file csv_writer.hpp
/// The one CSV writer (and record reader) of robosched: run --format csv, the event trace, sweep
/// results and summaries, the paper table, demonstrations, the joint-trajectory export.
///
/// CSV is written per RFC 4180 with "\n" line ends: fields are separated by commas, and a field
/// that holds a comma, a double quote, CR or LF is enclosed in double quotes with its quotes
/// doubled (`a,"b ""c"", d"`); every other field is written as it is. Numbers are written with
/// fmt's "{}" (the shortest text that reads back the same) unless a fixed number of decimals is
/// asked for.
///
/// The reader accepts what the writer writes: `SplitCsvRecord` splits one record into its fields
/// (unquoting quoted ones), `ReadCsvRecord` reads one record from a stream, joining the lines of a
/// quoted field that holds a line break.

#include <fmt/format.h>

#include <concepts>
#include <istream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

namespace robosched {

/// Appends `field` to `out` as one CSV field, quoted when it needs to be (no separator).
void AppendCsvField(std::string& out, std::string_view field);

/// `field` as one CSV field, quoted when it needs to be.
std::string CsvField(std::string_view field);

/// Builds CSV text row by row: the separators, the quoting and the line ends.
class CsvWriter {
 public:
  /// A text field, quoted when it needs to be.
  CsvWriter& Field(std::string_view text) {
    Separate();
    AppendCsvField(out_, text);
    return *this;
  }
  CsvWriter& Field(const char* text) { return Field(std::string_view(text)); }
  CsvWriter& Field(const std::string& text) { return Field(std::string_view(text)); }
  /// A number, as fmt's "{}" writes it.
  template <typename T>
  requires(std::integral<T> || std::floating_point<T>) &&
      (!std::same_as<T, bool>)CsvWriter& Field(T number) {
    Separate();
    fmt::format_to(std::back_inserter(out_), "{}", number);
    return *this;
  }
  /// A floating value with `decimals` fixed decimals.
  CsvWriter& Fixed(double number, int decimals) {
    Separate();
    fmt::format_to(std::back_inserter(out_), "{:.{}f}", number, decimals);
    return *this;
  }
  /// A header or record given whole: each of `fields`, then the line end.
  CsvWriter& Row(const std::vector<std::string>& fields);
  /// Ends the current record ("\n").
  CsvWriter& EndRow() {
    out_ += '\n';
    row_started_ = false;
    return *this;
  }

  /// The text written so far.
  const std::string& text() const { return out_; }
  /// Moves the text out; the writer is empty afterwards.
  std::string Take();

 private:
  void Separate() {
    if (row_started_) out_ += ',';
    row_started_ = true;
  }

  std::string out_;
  bool row_started_ = false;
};

/// The fields of one CSV record (without its line end). Quoted fields are unquoted ("" -> ");
/// throws std::invalid_argument, naming the column, for a quote that is not closed or text after
/// a closing quote.
std::vector<std::string> SplitCsvRecord(std::string_view record);

/// Reads one record from `in` into `record`, without its line end: one line, or several when a
/// quoted field holds line breaks (they are kept). False when `in` holds nothing more. When
/// `complete` is given it is set to false if the input ended before the record's line end (a
/// partial last record, e.g. from a writer that was interrupted).
bool ReadCsvRecord(std::istream& in, std::string& record, bool* complete = nullptr);

}  // namespace robosched
