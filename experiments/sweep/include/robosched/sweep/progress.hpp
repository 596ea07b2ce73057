#pragma once
/// @file progress.hpp
/// Progress of long work on stderr, for every robosched command (sweeps, validation, the paper
/// table, ...): on a terminal one line updated in place (a bar, counts, rate and ETA), redrawn
/// at most every 0.2 s; otherwise (a log file, a pipe, a batch job) a plain line every 10 s
/// (ROBOSCHED_PROGRESS_INTERVAL=SECONDS sets that period), so a log is never flooded. Progress
/// never goes to stdout, which carries the outputs users pipe. The clock and the output are
/// injectable (ProgressSettings), so the rate limiting can be tested without waiting.

#include <cstdint>
#include <functional>
#include <string>

namespace robosched::sweep {

/// How and where progress is shown.
struct ProgressSettings {
  std::string label = "sweep";     ///< Names the work in plain lines: "robosched: LABEL: ...".
  std::string unit = "points";     ///< Plural noun of what is counted ("motions", "runs").
  bool enabled = true;             ///< false: nothing is ever written.
  bool tty = false;                ///< One line updated in place ('\r') instead of plain lines.
  double tty_interval_s = 0.2;     ///< Least time between two redraws of the terminal line.
  double plain_interval_s = 10.0;  ///< Least time between two plain lines.
  /// Finish() writes "N UNIT in T s (R UNIT/s)". Without it, Finish writes that line only
  /// after plain lines (so that a log shows the end), and clears the terminal line.
  bool summary = true;
  std::function<double()> clock;                  ///< Seconds; default: the steady clock.
  std::function<void(const std::string&)> write;  ///< Default: stderr, flushed.
};

/// Settings for stderr: tty when stderr is a terminal, the plain period from the environment
/// variable ROBOSCHED_PROGRESS_INTERVAL (seconds > 0) when set.
ProgressSettings StderrProgress(std::string label, std::string unit = "points");

/// Counts `done` of `total` units of work and shows it, rate-limited. Not thread-safe: one
/// thread updates it.
class Progress {
 public:
  Progress(ProgressSettings settings, std::uint64_t total);
  /// On stderr (StderrProgress(label)), counting points; nothing when !enabled.
  Progress(bool enabled, std::uint64_t total, std::string label);

  /// `done` units are done; shown when the interval has passed since the last line (or
  /// `force`).
  void Update(std::uint64_t done, bool force = false);
  /// The total changed (work discovered on the way).
  void SetTotal(std::uint64_t total) { total_ = total; }
  /// Writes one line of other output (`line` without its newline) without garbling the
  /// terminal line: it is cleared first and redrawn by the next Update. Written even when
  /// progress is disabled.
  void Note(const std::string& line);
  /// The work is over: the last state and, as ProgressSettings::summary says, a summary line.
  void Finish(std::uint64_t done);
  /// Seconds since construction.
  double Elapsed() const;

 private:
  void Write(const std::string& text) const;
  std::string Summary(std::uint64_t done) const;

  ProgressSettings s_;
  std::uint64_t total_;
  double start_ = 0.0;
  double last_ = 0.0;         ///< Elapsed() at the last line.
  bool drawn_ = false;        ///< The terminal line is on screen.
  bool plain_lines_ = false;  ///< At least one plain line was written.
};

}  // namespace robosched::sweep
