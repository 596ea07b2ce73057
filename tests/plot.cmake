# The plot commands: the PNGs and the bars drawn, read back from the scripts' data output.
robosched_add_test(plot_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/plot/plot_cli_test.cpp
  LIBS robosched::sim
  CLI ROBOSCHED_CLI)
