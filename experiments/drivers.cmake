# The fake robot server on the command line (robosched fake-robot).
target_sources(robosched PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/fake_robot_command.cpp)
target_link_libraries(robosched PRIVATE robosched::drivers)
