# robosched::experiments (the table, sweeps) and the robosched command line.
robosched_add_library(experiments
  src/paper_table.cpp
)
target_include_directories(robosched_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(robosched_experiments PUBLIC robosched::sim)

add_subdirectory(sweep)
add_subdirectory(calibrate)

# How every command's errors become exit codes (exit_codes.hpp), shared with its tests.
add_library(robosched_cli_exit STATIC src/exit_codes.cpp)
target_include_directories(robosched_cli_exit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(robosched_cli_exit PUBLIC CLI11::CLI11 PRIVATE robosched::behaviors fmt::fmt
                                                                   robosched_options)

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
                                         robosched::sim_validation robosched_cli_exit CLI11::CLI11
                                         robosched_options)

# The command groups: their sources and the libraries they call.
foreach(part robot sweep validate executor drivers calibrate calibrate_journal)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
endforeach()
