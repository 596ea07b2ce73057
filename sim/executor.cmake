# The one event interface between the coordinator and the robot, and the real-time executor.
target_sources(robosched_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/robot_interface.cpp
)
