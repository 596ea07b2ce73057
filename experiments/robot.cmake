target_sources(robosched PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/robot_commands.cpp)
target_link_libraries(robosched PRIVATE robosched::planning)
