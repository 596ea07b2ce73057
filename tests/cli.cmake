# Tests of the command layer: how errors become exit codes (library) and the exit codes and
# help of the robosched executable.
robosched_add_test(cli_exit_codes_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli/exit_codes_test.cpp
  LIBS robosched_cli_exit robosched::sim
)
robosched_add_test(cli_exit_codes_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli/exit_codes_cli_test.cpp
  LIBS robosched::sim
  CLI ROBOSCHED_CLI
)
# The progress reporter of every command (library), and -q/-v and progress of the executable.
robosched_add_test(cli_progress_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli/progress_test.cpp
  LIBS robosched::sweep
)
robosched_add_test(cli_verbosity_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli/verbosity_cli_test.cpp
  LIBS robosched::sim
  CLI ROBOSCHED_CLI
)
# The allocator settings the executable re-executes itself with for large inputs.
robosched_add_test(cli_allocator_tuning_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli/allocator_tuning_cli_test.cpp
  LIBS robosched::sim
  CLI ROBOSCHED_CLI
)
