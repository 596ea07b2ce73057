#pragma once
/// @file allocator_tuning.hpp
/// glibc malloc settings for large runs, applied by re-executing the program once.
///
/// A run of 10^5 processes touches about 0.6 GB of small tables. With glibc's defaults the
/// heap grows a little at a time, large vectors move through fresh mmap regions as they grow,
/// and every 4 KiB page is faulted in separately; the TLB then misses on most table accesses.
/// The settings below let malloc back its heap with transparent huge pages (`hugetlb=1`,
/// madvise mode), grow it in 64 MiB steps, keep vectors up to 32 MiB on the heap and not
/// return freed memory below 1 GiB to the kernel. Results do not change (allocation addresses
/// never reach an output); the cost does (docs/performance.md, "Allocator settings").
///
/// glibc reads its tunables only at program start, so the program re-executes itself once
/// with GLIBC_TUNABLES set. That costs a second program start (about 50 ms with this many
/// shared libraries), so the command line does it only when its input files are large enough
/// for the run to gain more (`min_input_bytes`). Nothing happens when:
///   - ROBOSCHED_MALLOC_TUNING=0 is set (opt out), or GLIBC_TUNABLES is already set (the
///     user's own settings are kept, and the re-executed program sees ours);
///   - the program runs under valgrind (a re-executed child would run outside the tool);
///   - the files named on the command line total less than `min_input_bytes`;
///   - the C library is not glibc, or /proc/self/exe cannot be executed (it carries on as is).

namespace robosched {

/// The GLIBC_TUNABLES value the re-executed program gets.
inline constexpr const char* kAllocatorTunables =
    "glibc.malloc.hugetlb=1:glibc.malloc.top_pad=67108864:glibc.malloc.mmap_threshold=33554432:"
    "glibc.malloc.trim_threshold=1073741824";

/// Inputs from which the command line re-executes: 1 MiB, about 15,000 `jobs:` lines. Below
/// that a run's tables fit the caches and the second start would cost more than it saves.
inline constexpr unsigned long long kTuneFromInputBytes = 1ull << 20;

/// Call first thing in main(): returns only if the program goes on without re-executing (or
/// is the re-executed one). `min_input_bytes`: re-execute only if the arguments that name
/// regular files total at least this many bytes (0: always).
void TuneAllocatorOrReexec(char** argv, unsigned long long min_input_bytes = 0);

/// True when this program runs with the settings above (it was re-executed with them).
bool AllocatorTuned();

}  // namespace robosched
