#include "robosched/sweep/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace robosched::sweep {
namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// m:ss, or h:mm:ss from an hour on.
std::string Clock(double s) {
  const auto t = static_cast<long long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}

/// Whole units per second from 10 on, two significant digits below.
std::string Rate(double r) {
  return r >= 10.0 ? fmt::format("{:.0f}", r) : fmt::format("{:.2g}", r);
}

}  // namespace

ProgressSettings StderrProgress(std::string label, std::string unit) {
  ProgressSettings s;
  s.label = std::move(label);
  s.unit = std::move(unit);
  s.tty = ::isatty(2) == 1;
  if (const char* env = std::getenv("ROBOSCHED_PROGRESS_INTERVAL")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && *end == '\0' && std::isfinite(v) && v > 0.0) s.plain_interval_s = v;
  }
  return s;
}

Progress::Progress(ProgressSettings settings, std::uint64_t total)
    : s_(std::move(settings)), total_(total) {
  if (!s_.clock) s_.clock = SteadySeconds;
  start_ = s_.clock();
}

Progress::Progress(bool enabled, std::uint64_t total, std::string label)
    : Progress(
          [&] {
            ProgressSettings s = StderrProgress(std::move(label));
            s.enabled = enabled;
            return s;
          }(),
          total) {}

double Progress::Elapsed() const { return s_.clock() - start_; }

void Progress::Write(const std::string& text) const {
  if (s_.write) {
    s_.write(text);
  } else {
    std::fputs(text.c_str(), stderr);
    std::fflush(stderr);
  }
}

void Progress::Update(std::uint64_t done, bool force) {
  if (!s_.enabled) return;
  const double t = Elapsed();
  if (!force && t - last_ < (s_.tty ? s_.tty_interval_s : s_.plain_interval_s)) return;
  last_ = t;
  const double rate = t > 0 ? static_cast<double>(done) / t : 0.0;
  const double left = done < total_ ? static_cast<double>(total_ - done) : 0.0;
  const std::string eta = rate > 0 ? Clock(left / rate) : "?";
  const double frac =
      total_ ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total_)) : 1.0;
  if (s_.tty) {
    constexpr int kWidth = 30;
    const int fill = static_cast<int>(frac * kWidth);
    Write(fmt::format("\r{:5.1f}% [{}{}] {}/{} {}  {} {}/s  ETA {}   ", frac * 100,
                      std::string(static_cast<std::size_t>(fill), '#'),
                      std::string(static_cast<std::size_t>(kWidth - fill), ' '), done, total_,
                      s_.unit, Rate(rate), s_.unit, eta));
    drawn_ = true;
  } else {
    Write(fmt::format("robosched: {}: {}/{} {} ({:.1f}%), {} {}/s, ETA {}\n", s_.label, done,
                      total_, s_.unit, frac * 100, Rate(rate), s_.unit, eta));
    plain_lines_ = true;
  }
}

void Progress::Note(const std::string& line) {
  if (drawn_) {
    Write("\r\033[K");
    drawn_ = false;
    last_ = -s_.tty_interval_s;  // redraw at the next Update
  }
  Write(line + "\n");
}

std::string Progress::Summary(std::uint64_t done) const {
  const double t = Elapsed();
  return fmt::format("robosched: {}: {} {} in {:.2f} s ({} {}/s)\n", s_.label, done, s_.unit, t,
                     Rate(t > 0 ? static_cast<double>(done) / t : 0.0), s_.unit);
}

void Progress::Finish(std::uint64_t done) {
  if (!s_.enabled) return;
  if (s_.tty && (drawn_ || s_.summary)) {
    if (s_.summary) {
      Update(done, true);
      Write("\n");
    } else {
      Write("\r\033[K");
    }
    drawn_ = false;
  }
  if (s_.summary || plain_lines_) Write(Summary(done));
}

}  // namespace robosched::sweep
