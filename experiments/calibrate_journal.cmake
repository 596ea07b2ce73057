# calibrate-journal: fit the robot's timing from executor journals (robosched::calibrate).
target_sources(robosched PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/calibrate_journal_command.cpp)
target_link_libraries(robosched PRIVATE robosched::calibrate robosched::drivers yaml-cpp)
