# The calibrate command of the robosched CLI (the engine is robosched::calibrate,
# experiments/calibrate/).
target_sources(robosched PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/calibrate_command.cpp)
target_link_libraries(robosched PRIVATE robosched::calibrate)
