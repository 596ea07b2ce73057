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
