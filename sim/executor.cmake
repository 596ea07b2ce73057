# The one event interface between the coordinator and the robot (in robosched::sim), and the
# real-time executor (journal, wall-clock robot) in robosched::sim_executor.
target_sources(robosched_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/robot_interface.cpp
)
# nlohmann_json is PRIVATE: the journal's JSON stays inside journal.cpp.
robosched_add_library(sim_executor src/journal.cpp src/realtime_robot.cpp)
target_link_libraries(robosched_sim_executor
  PUBLIC robosched::sim PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
