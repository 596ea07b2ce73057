target_sources(robosched PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/sweep_commands.cpp)
