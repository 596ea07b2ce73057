#include "robosched/sim/sim_time.hpp"

#include <fmt/format.h>

#include <cstdlib>

namespace robosched {

void SimTime::ThrowOutOfRange(double s) {
  throw std::out_of_range(fmt::format(
      "a time of {} s is beyond what the nanosecond clock holds (about +-292 years)", s));
}

std::string FormatSeconds(SimTime t) {
  const std::int64_t ns = t.ns();
  const std::uint64_t mag =
      ns < 0 ? static_cast<std::uint64_t>(-(ns + 1)) + 1 : static_cast<std::uint64_t>(ns);
  return fmt::format("{}{}.{:09d}", ns < 0 ? "-" : "", mag / 1000000000ULL, mag % 1000000000ULL);
}

}  // namespace robosched
