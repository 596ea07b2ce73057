# execute: the real-time executor on the command line (drivers from robosched::drivers).
target_sources(robosched PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/execute_commands.cpp)
target_link_libraries(robosched PRIVATE robosched::drivers robosched::sim_executor)
