# Validation: the simulator's motion records, the validator and the validate command.
robosched_add_test(motion_record_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/motion_record_test.cpp
  LIBS robosched::sim)
robosched_add_test(validation_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/validation_test.cpp
  LIBS robosched::sim_validation robosched::sim_physics)
robosched_add_test(physics_integration_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/physics_integration_test.cpp
  LIBS robosched::sim_validation robosched::sim_physics)
robosched_add_test(validate_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/validate_cli_test.cpp
  LIBS robosched::sim
  CLI ROBOSCHED_CLI)
# A user's own robot (URDF + SRDF, tool frame) through validate and reach.
robosched_add_test(own_robot_cli_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/own_robot_cli_test.cpp
  LIBS robosched::sim
  CLI ROBOSCHED_CLI)
# The robot section of a scenario (own robot keys) and the layout warnings.
robosched_add_test(workcell_checks_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/layout_warnings_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/validate/robot_section_test.cpp
  LIBS robosched::sim_validation)
# Deploy areas anywhere on the table: layout warnings, and validate checking run's deposits.
robosched_add_test(deploy_layout_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/deploy_layout_test.cpp
  LIBS robosched::sim_validation
  CLI ROBOSCHED_CLI)
