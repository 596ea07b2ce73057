# Tests of single-shot learning.
robosched_add_test(learning_tests
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_io_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_segmentation_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_generalization_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_behavior_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_transfer_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_import_test.cpp
  LIBS robosched::behaviors
)

# The learn / generalize / demo-generate commands, driven through the robosched executable.
robosched_add_test(learning_cli_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/behaviors/learning_cli_test.cpp
  LIBS robosched::behaviors
  CLI ROBOSCHED_LEARN_CLI
)
