# Tests of single-shot learning.
robosched_add_test(learning_tests
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_io_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_segmentation_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_generalization_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_behavior_test.cpp
  LIBS robosched::behaviors
)

# The learning subcommands alone, with a tiny main, until the robosched executable carries them
# (experiments/src/learn_commands.cpp); the CLI test drives it.
add_executable(robosched_learn_cli
  ${PROJECT_SOURCE_DIR}/experiments/src/learn_commands.cpp
  ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_cli_main.cpp
)
target_include_directories(robosched_learn_cli PRIVATE ${PROJECT_SOURCE_DIR}/experiments/src)
target_compile_definitions(robosched_learn_cli PRIVATE
  ROBOSCHED_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/experiments")
target_link_libraries(robosched_learn_cli PRIVATE robosched::behaviors CLI11::CLI11 robosched_options)

robosched_add_test(learning_cli_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_cli_test.cpp
  LIBS robosched::behaviors
)
target_compile_definitions(learning_cli_tests PRIVATE
  ROBOSCHED_LEARN_CLI="$<TARGET_FILE:robosched_learn_cli>")
add_dependencies(learning_cli_tests robosched_learn_cli)
