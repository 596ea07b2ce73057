# Parameter sweeps (docs/sweeps.md): the robosched_sweep library (sweep files, the ordered
# thread pool and MPI runner, CSV/SQLite results, summaries) and the sweep/merge/summarize
# commands of the robosched CLI.
add_library(robosched_sweep STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep_runner.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep_summary.cpp
)
add_library(robosched::sweep ALIAS robosched_sweep)
target_include_directories(robosched_sweep PUBLIC ${CMAKE_CURRENT_LIST_DIR}/src)
find_package(Threads REQUIRED)
target_link_libraries(robosched_sweep
  PUBLIC robosched::sim
  PRIVATE robosched_options MPI::MPI_CXX SQLite::SQLite3 Threads::Threads fmt::fmt yaml-cpp)

target_sources(robosched PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/sweep_commands.cpp)
target_link_libraries(robosched PRIVATE robosched::sweep)
