# Tests of the robot model (planning/): URDF and SRDF loading, meshes, kinematics, IK.
robosched_add_test(robot_model_tests
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/planning/robot_model_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/planning/inverse_kinematics_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/planning/mesh_io_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/planning/srdf_test.cpp
  LIBS robosched::planning
)

# The robot command, driven through the robosched executable.
robosched_add_test(robot_cli_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planning/robot_cli_test.cpp
  LIBS robosched::planning
)
target_compile_definitions(robot_cli_tests PRIVATE ROBOSCHED_CLI="$<TARGET_FILE:robosched>")
add_dependencies(robot_cli_tests robosched)

# Robot descriptions within bounds: XML depth and size, the kinematic tree, mesh limits.
robosched_add_test(urdf_limits_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planning/urdf_limits_test.cpp
  LIBS robosched::planning
)
target_compile_definitions(urdf_limits_test PRIVATE ROBOSCHED_CLI="$<TARGET_FILE:robosched>")
add_dependencies(urdf_limits_test robosched)
