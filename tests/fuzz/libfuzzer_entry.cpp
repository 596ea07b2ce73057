// The libFuzzer entry of one target; ROBOSCHED_FUZZ_ENTRY names its function (CMake sets it).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  robosched::fuzz::ROBOSCHED_FUZZ_ENTRY(
      std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
