# The plot commands: the PNGs and the bars drawn, read back from the scripts' data output.
robosched_add_test(plot_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/plot/plot_cli_test.cpp
  LIBS robosched::sim)
target_compile_definitions(plot_cli_test PRIVATE ROBOSCHED_CLI="$<TARGET_FILE:robosched>")
add_dependencies(plot_cli_test robosched)
