#include "robosched/sim/sim_time.hpp"

#include <fmt/format.h>

#include <cstdlib>

namespace robosched {

std::string FormatSeconds(SimTime t) {
  const std::int64_t ns = t.ns();
  const std::uint64_t mag =
      ns < 0 ? static_cast<std::uint64_t>(-(ns + 1)) + 1 : static_cast<std::uint64_t>(ns);
  return fmt::format("{}{}.{:09d}", ns < 0 ? "-" : "", mag / 1000000000ULL, mag % 1000000000ULL);
}

}  // namespace robosched
