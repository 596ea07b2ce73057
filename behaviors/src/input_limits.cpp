#include "robosched/behaviors/input_limits.hpp"

#include <fmt/format.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::input {
namespace {

/// Appends byte `c` of a value, escaping what would break a one-line message.
void AppendEscaped(std::string& out, char c) {
  const auto u = static_cast<unsigned char>(c);
  switch (c) {
    case '\n':
      out += "\\n";
      return;
    case '\r':
      out += "\\r";
      return;
    case '\t':
      out += "\\t";
      return;
    default:
      break;
  }
  if (u < 0x20 || u == 0x7f) {
    out += fmt::format("\\x{:02x}", u);
  } else {
    out += c;
  }
}

/// Where to cut `value` so at most `max_chars` bytes are kept without splitting a UTF-8
/// sequence.
std::size_t CutPoint(std::string_view value, std::size_t max_chars) {
  std::size_t cut = std::min(max_chars, value.size());
  if (cut == value.size()) return cut;
  // Back up over continuation bytes (10xxxxxx) to the start of the character that would be cut.
  while (cut > 0 && (static_cast<unsigned char>(value[cut]) & 0xC0) == 0x80) --cut;
  return cut;
}

[[noreturn]] void TooLongLine(const std::string& source, int line, std::uint64_t bytes,
                              bool at_least, const TextLimits& limits) {
  throw InputError(
      source, line, "(line)",
      fmt::format("line of {}{} bytes is longer than the {} limit of {} bytes per "
                  "line",
                  at_least ? "at least " : "", bytes, limits.kind, limits.max_line_bytes));
}

[[noreturn]] void TooBig(const std::string& source, std::uint64_t bytes, bool at_least,
                         const TextLimits& limits) {
  throw InputError(
      source, 0, "(file)",
      fmt::format("file of {}{} bytes is larger than the {} limit of {} bytes ({} MiB)",
                  at_least ? "at least " : "", bytes, limits.kind, limits.max_file_bytes,
                  limits.max_file_bytes / kMiB));
}

/// Line lengths of one chunk of text; `line` and `line_bytes` carry over between chunks.
void ScanLines(std::string_view chunk, const std::string& source, const TextLimits& limits,
               int* line, std::uint64_t* line_bytes) {
  const char* p = chunk.data();
  const char* const end = p + chunk.size();
  while (p < end) {
    const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
    const char* stop = nl != nullptr ? static_cast<const char*>(nl) : end;
    *line_bytes += static_cast<std::uint64_t>(stop - p);
    if (limits.max_line_bytes > 0 && *line_bytes > limits.max_line_bytes) {
      TooLongLine(source, *line, *line_bytes, nl == nullptr, limits);
    }
    if (nl == nullptr) break;
    ++*line;
    *line_bytes = 0;
    p = stop + 1;
  }
}

}  // namespace

std::string Clip(std::string_view value, std::size_t max_chars) {
  const std::size_t cut = CutPoint(value, max_chars);
  std::string out;
  out.reserve(cut + 32);
  for (std::size_t i = 0; i < cut; ++i) AppendEscaped(out, value[i]);
  if (cut < value.size()) out += fmt::format("... ({} bytes)", value.size());
  return out;
}

std::string Quote(std::string_view value) {
  const std::size_t cut = CutPoint(value, kMaxQuotedChars);
  std::string out = "'";
  out.reserve(cut + 32);
  for (std::size_t i = 0; i < cut; ++i) AppendEscaped(out, value[i]);
  if (cut < value.size()) {
    out += fmt::format("...' ({} bytes)", value.size());
  } else {
    out += '\'';
  }
  return out;
}

void CheckText(std::string_view text, const std::string& source, const TextLimits& limits) {
  if (limits.max_file_bytes > 0 && text.size() > limits.max_file_bytes)
    TooBig(source, text.size(), false, limits);
  if (limits.max_line_bytes == 0) return;
  int line = 1;
  std::uint64_t line_bytes = 0;
  ScanLines(text, source, limits, &line, &line_bytes);
}

std::string ReadTextFile(const std::string& path, const TextLimits& limits) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path, 0, "(file)", "cannot open file");
  if (fs::is_directory(status))
    throw InputError(path, 0, "(file)", "is a directory; expected a file");
  if (fs::is_regular_file(status)) {
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && limits.max_file_bytes > 0 && size > limits.max_file_bytes)
      TooBig(path, size, false, limits);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "(file)", "cannot open file");
  // Read in chunks, checking as we go: a pipe has no size, and a file can grow while read.
  std::string text;
  std::array<char, 64 * 1024> buffer{};
  int line = 1;
  std::uint64_t line_bytes = 0;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    const std::string_view chunk(buffer.data(), got);
    if (limits.max_file_bytes > 0 && text.size() + got > limits.max_file_bytes)
      TooBig(path, text.size() + got, true, limits);
    ScanLines(chunk, path, limits, &line, &line_bytes);
    text.append(chunk);
  }
  if (in.bad()) throw InputError(path, 0, "(file)", "error while reading the file");
  return text;
}

double CheckSeconds(double seconds, const std::string& source, int line, const std::string& field,
                    double min_s) {
  if (std::isfinite(seconds) && seconds < min_s) {
    throw InputError(
        source, line, field,
        min_s == 0.0  ? fmt::format("expected a time >= 0 s, got {}", seconds)
        : min_s > 0.0 ? fmt::format("expected a time > 0 s (at least {} s), got {}", min_s, seconds)
                      : fmt::format("expected a time >= {} s, got {}", min_s, seconds));
  }
  if (!std::isfinite(seconds) || std::abs(seconds) > kMaxInputSeconds ||
      !SecondsToNanoseconds(seconds)) {
    throw InputError(source, line, field,
                     fmt::format("expected a time of at most {} s (100 years; the clock counts "
                                 "integer nanoseconds), got {}",
                                 kMaxInputSeconds, seconds));
  }
  return seconds;
}

double CheckRange(double value, double lo, double hi, const std::string& source, int line,
                  const std::string& field, std::string_view unit) {
  if (!(value >= lo && value <= hi)) {
    throw InputError(source, line, field,
                     fmt::format("expected a value in [{}, {}] {}, got {}", lo, hi, unit, value));
  }
  return value;
}

}  // namespace robosched::input
