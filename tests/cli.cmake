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
