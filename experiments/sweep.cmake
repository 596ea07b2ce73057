# The sweep, merge and summarize commands of the robosched CLI (the engine is robosched::sweep,
# experiments/sweep/).
target_sources(robosched PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/sweep_commands.cpp)
target_link_libraries(robosched PRIVATE robosched::sweep)
