# robosched::experiments (the table, sweeps) and the robosched command line.
robosched_add_library(experiments
  src/paper_table.cpp
)
target_include_directories(robosched_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(robosched_experiments PUBLIC robosched::sim)

add_executable(robosched
  src/core_commands.cpp
  src/learn_commands.cpp
  src/main.cpp
  src/plot_script.cpp
  src/plot_commands.cpp
  src/cli_shared.cpp
)
target_compile_definitions(robosched PRIVATE ROBOSCHED_EXPERIMENTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(robosched PRIVATE robosched::experiments robosched::sim_physics
                                         robosched::sim_validation CLI11::CLI11 robosched_options)

# Command groups of later capabilities add their sources and links here.
foreach(part robot sweep validate executor drivers)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake OPTIONAL)
endforeach()
