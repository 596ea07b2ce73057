# Tests of the robot model (planning/): URDF loading, meshes, kinematics, IK.
robosched_add_test(robot_model_tests
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/planning/robot_model_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/planning/inverse_kinematics_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/planning/mesh_io_test.cpp
  LIBS robosched::planning robosched::behaviors
)

# The robot command, driven through the robosched executable.
robosched_add_test(robot_cli_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planning/robot_cli_test.cpp
  LIBS robosched::planning
  CLI ROBOSCHED_CLI
)

# Robot descriptions within bounds: XML depth and size, the kinematic tree, mesh limits.
robosched_add_test(urdf_limits_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planning/urdf_limits_test.cpp
  LIBS robosched::planning
  CLI ROBOSCHED_CLI
)
