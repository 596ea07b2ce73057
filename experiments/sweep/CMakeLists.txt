# robosched::sweep: parameter sweeps as a library (docs/sweeps.md): sweep files and their
# points, the ordered thread pool and the MPI runner, CSV/SQLite results (writing, resuming,
# reading, merging) and summaries. Public headers under include/robosched/sweep/; the
# sweep/merge/summarize commands of the CLI only parse arguments and call it.
robosched_add_library(sweep
  src/results.cpp
  src/runner.cpp
  src/progress.cpp
  src/summary.cpp
  src/sweep.cpp
)
target_link_libraries(robosched_sweep
  PUBLIC robosched::sim
  PRIVATE MPI::MPI_CXX SQLite::SQLite3 Threads::Threads fmt::fmt yaml-cpp)
