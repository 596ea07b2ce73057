# The one event interface between the coordinator and the robot (in robosched::sim), and the
# real-time executor (journal, wall-clock robot) in robosched::sim_executor.
target_sources(robosched_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/robot_interface.cpp
)
add_library(robosched_sim_executor
  ${CMAKE_CURRENT_LIST_DIR}/src/journal.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/realtime_robot.cpp
)
add_library(robosched::sim_executor ALIAS robosched_sim_executor)
target_link_libraries(robosched_sim_executor
  PUBLIC robosched::sim nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt $<BUILD_INTERFACE:robosched_options>)
