# Tests of parameter sweeps: sweep files, the runner, results files, summaries (library), and
# the sweep / merge / summarize / run --from-sweep commands (through the robosched executable,
# with mpirun when it is installed).
robosched_add_test(sweep_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sweep/sweep_test.cpp
  LIBS robosched::sweep
)
robosched_add_test(sweep_cli_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sweep/sweep_cli_test.cpp
  LIBS robosched::sweep
  CLI ROBOSCHED_SWEEP_CLI
)
# The library alone: only robosched::sweep and its public headers.
robosched_add_test(sweep_library_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sweep/sweep_library_test.cpp
  LIBS robosched::sweep
)
