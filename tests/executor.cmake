# The real-time executor: the coordinator's robot seam, the journal, runs on the fake robot and
# the execute command.
robosched_add_test(robot_port_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/executor/robot_port_test.cpp
  LIBS robosched::sim)
target_include_directories(robot_port_test PRIVATE ${CMAKE_CURRENT_LIST_DIR})
