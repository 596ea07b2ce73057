target_sources(robosched PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/validate_commands.cpp
                                 ${CMAKE_CURRENT_SOURCE_DIR}/src/reach_command.cpp)
