#pragma once
/// @file sim_time.hpp
/// Simulated time: an integer count of nanoseconds, so event order never depends on rounding.

#include <cmath>
#include <compare>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "robosched/behaviors/input_limits.hpp"

namespace robosched {

/// A point in simulated time or a duration, in integer nanoseconds. Trivially copyable.
class SimTime {
 public:
  constexpr SimTime() = default;
  static constexpr SimTime Nanoseconds(std::int64_t ns) { return SimTime(ns); }
  /// Rounds seconds to the nearest nanosecond (ties away from zero, as std::llround). A value
  /// the clock cannot hold (not finite, or beyond about +-292 years) throws std::out_of_range:
  /// readers refuse such input with its file and field first (input::CheckSeconds), so this
  /// only guards values computed from checked ones.
  static SimTime Seconds(double s) {
    const auto ns = input::SecondsToNanoseconds(s);
    if (!ns) ThrowOutOfRange(s);
    return SimTime(*ns);
  }
  static constexpr SimTime Zero() { return SimTime(0); }
  static constexpr SimTime Max() { return SimTime(INT64_MAX); }

  constexpr std::int64_t ns() const { return ns_; }
  double seconds() const { return static_cast<double>(ns_) * 1e-9; }

  constexpr auto operator<=>(const SimTime&) const = default;
  constexpr SimTime operator+(SimTime o) const { return SimTime(ns_ + o.ns_); }
  constexpr SimTime operator-(SimTime o) const { return SimTime(ns_ - o.ns_); }
  constexpr SimTime& operator+=(SimTime o) {
    ns_ += o.ns_;
    return *this;
  }
  constexpr SimTime& operator-=(SimTime o) {
    ns_ -= o.ns_;
    return *this;
  }

 private:
  constexpr explicit SimTime(std::int64_t ns) : ns_(ns) {}
  [[noreturn]] static void ThrowOutOfRange(double s);
  std::int64_t ns_ = 0;
};

/// Exact decimal seconds with nine fractional digits, e.g. "12.500000000".
std::string FormatSeconds(SimTime t);

}  // namespace robosched
