#include "robosched/common/allocator_tuning.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace robosched {

void TuneAllocatorOrReexec(char** argv, unsigned long long min_input_bytes) {
#if defined(__GLIBC__) && defined(__linux__)
  const char* opt = std::getenv("ROBOSCHED_MALLOC_TUNING");
  if (opt != nullptr && std::strcmp(opt, "0") == 0) return;
  if (std::getenv("GLIBC_TUNABLES") != nullptr) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload != nullptr && std::strstr(preload, "vgpreload") != nullptr) return;  // valgrind
  if (argv == nullptr || argv[0] == nullptr) return;
  if (min_input_bytes > 0) {
    unsigned long long input = 0;
    for (char** a = argv + 1; *a != nullptr; ++a) {
      struct stat st {};
      if (stat(*a, &st) == 0 && S_ISREG(st.st_mode))
        input += static_cast<unsigned long long>(st.st_size);
    }
    if (input < min_input_bytes) return;
  }
  if (setenv("GLIBC_TUNABLES", kAllocatorTunables, 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GLIBC_TUNABLES");  // could not re-execute: carry on with the defaults
#else
  (void)argv;
  (void)min_input_bytes;
#endif
}

bool AllocatorTuned() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return tunables != nullptr && std::strcmp(tunables, kAllocatorTunables) == 0;
}

}  // namespace robosched
