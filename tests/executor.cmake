# The real-time executor: the coordinator's robot seam, the journal, runs on the fake robot and
# the execute command.
robosched_add_test(robot_port_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/executor/robot_port_test.cpp
  LIBS robosched::sim_executor)
robosched_add_test(fake_robot_run_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/executor/fake_robot_run_test.cpp
  LIBS robosched::sim_executor robosched::drivers nlohmann_json::nlohmann_json)
robosched_add_test(execute_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/executor/execute_cli_test.cpp
  LIBS robosched::sim robosched::drivers nlohmann_json::nlohmann_json
  CLI ROBOSCHED_CLI
  DEFINES ASIO_STANDALONE ASIO_NO_DEPRECATED)
robosched_add_test(hostile_robot_run_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/executor/hostile_robot_run_test.cpp
  LIBS robosched::sim_executor robosched::drivers nlohmann_json::nlohmann_json
  DEFINES ASIO_STANDALONE ASIO_NO_DEPRECATED)
