#pragma once
/// @file input_limits.hpp
/// What robosched accepts from a file, and the helpers every reader uses to hold to it: values
/// quoted in messages (at most kMaxQuotedChars of them), text files read within a size and a
/// line-length cap, and times, lengths and speeds checked against what the integer nanosecond
/// clock and the model can represent. The limits are listed for users in
/// docs/scenario-format.md ("Limits").

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace robosched::input {

// ---------------------------------------------------------------- values in messages

/// An error message quotes at most this many characters of any value.
inline constexpr std::size_t kMaxQuotedChars = 80;

/// `value` for an error message, in single quotes: control characters escaped (\n, \t, \xNN),
/// and a value longer than kMaxQuotedChars cut (at a UTF-8 character boundary) and marked with
/// its size, e.g. 'xxxxxxxx...' (52428800 bytes). Short printable values come out as '{value}'.
std::string Quote(std::string_view value);
/// The same cut and escaping, without the quotes (for names inside a field path).
std::string Clip(std::string_view value, std::size_t max_chars = kMaxQuotedChars);

// ---------------------------------------------------------------- file and line sizes

/// Caps on a text file: total size (checked before it is read) and the length of one line.
struct TextLimits {
  std::uint64_t max_file_bytes = 0;  ///< 0: not limited.
  std::size_t max_line_bytes = 0;    ///< 0: not limited (binary data, minified XML).
  const char* kind = "file";         ///< What the file is, for messages ("YAML file").
};

inline constexpr std::uint64_t kKiB = 1024;
inline constexpr std::uint64_t kMiB = 1024 * kKiB;

/// Scenario, behavior, scene, object and sweep files.
inline constexpr TextLimits kYamlLimits{16 * kMiB, 64 * kKiB, "YAML file"};
/// Trajectory and demonstration CSV files (one sample per line, nine numbers).
inline constexpr TextLimits kTrajectoryCsvLimits{64 * kMiB, 4 * kKiB, "trajectory CSV"};

/// Reads a whole file within `limits`. Throws InputError (file, line, what was expected) for a
/// missing or unreadable file, a directory, a file over max_file_bytes (refused from its size,
/// before it is read) and a line over max_line_bytes (reading stops at that line).
std::string ReadTextFile(const std::string& path, const TextLimits& limits);
/// Checks text already in memory against `limits`; `source` names it in errors.
void CheckText(std::string_view text, const std::string& source, const TextLimits& limits);

// ---------------------------------------------------------------- times

/// The nanosecond count of `seconds`, rounded to nearest (ties away from zero, as std::llround),
/// or nothing when it is not finite or does not fit the clock's int64 (|s| >= 2^63 ns, about
/// 292 years). The one conversion of seconds to clock ticks (SimTime::Seconds uses it).
inline std::optional<std::int64_t> SecondsToNanoseconds(double seconds) {
  const double ns = seconds * 1e9;
  // 2^63 exactly; every double below it rounds to a value that fits.
  constexpr double kLimit = 9223372036854775808.0;
  if (!(std::abs(ns) < kLimit)) return std::nullopt;
  return static_cast<std::int64_t>(std::llround(ns));
}

/// The longest time or duration accepted from a file: 100 years (3.15576e9 s). The clock holds
/// about 292 years, so a sum of two such values (a start plus a duration) still fits.
inline constexpr double kMaxInputSeconds = 100.0 * 365.25 * 86400.0;

/// Checks a time or duration read from a file: finite and in [min_s, kMaxInputSeconds] (so the
/// clock can hold it). Returns `seconds`; throws InputError naming `field` otherwise.
double CheckSeconds(double seconds, const std::string& source, int line, const std::string& field,
                    double min_s = 0.0);

// ---------------------------------------------------------------- physical ranges

/// The largest coordinate, size or radius accepted: 1 km. A workcell is metres across; more is
/// surely a unit mistake (and 1e308 m turns every motion time into infinity).
inline constexpr double kMaxLengthM = 1000.0;
/// Robot speeds: below the minimum a move across the workcell outlasts the clock; above the
/// maximum it is surely a mistake (the fastest industrial arms move a few m/s, tens of rad/s).
inline constexpr double kMinLinearSpeedMPerS = 1e-6;
inline constexpr double kMaxLinearSpeedMPerS = 100.0;
inline constexpr double kMinAngularSpeedRadPerS = 1e-6;
inline constexpr double kMaxAngularSpeedRadPerS = 1000.0;
/// The shortest round-robin time slice: one microsecond (a shorter one is surely a mistake and
/// below a nanosecond it would round to zero).
inline constexpr double kMinQuantumS = 1e-6;

/// Checks that `value` is in [lo, hi]; throws InputError naming `field`, the range and `unit`.
double CheckRange(double value, double lo, double hi, const std::string& source, int line,
                  const std::string& field, std::string_view unit);

}  // namespace robosched::input
