# The one event interface between the coordinator and the robot, and the real-time executor.
target_sources(robosched_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/robot_interface.cpp
)
target_sources(robosched_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/journal.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/realtime_robot.cpp
)
target_link_libraries(robosched_sim PUBLIC nlohmann_json::nlohmann_json)
