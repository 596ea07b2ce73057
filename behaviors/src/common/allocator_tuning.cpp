#include "robosched/common/allocator_tuning.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace robosched {

void TuneAllocatorOrReexec(char** argv) {
#if defined(__GLIBC__) && defined(__linux__)
  const char* opt = std::getenv("ROBOSCHED_MALLOC_TUNING");
  if (opt != nullptr && std::strcmp(opt, "0") == 0) return;
  if (std::getenv("GLIBC_TUNABLES") != nullptr) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload != nullptr && std::strstr(preload, "vgpreload") != nullptr) return;  // valgrind
  if (argv == nullptr || argv[0] == nullptr) return;
  if (setenv("GLIBC_TUNABLES", kAllocatorTunables, 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GLIBC_TUNABLES");  // could not re-execute: carry on with the defaults
#else
  (void)argv;
#endif
}

}  // namespace robosched
