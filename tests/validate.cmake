# Validation: the simulator's motion records, the validator and the validate command.
robosched_add_test(motion_record_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/motion_record_test.cpp
  LIBS robosched::sim)
target_include_directories(motion_record_test PRIVATE ${CMAKE_CURRENT_LIST_DIR})
robosched_add_test(validation_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/validation_test.cpp
  LIBS robosched::sim)
target_include_directories(validation_test PRIVATE ${CMAKE_CURRENT_LIST_DIR})
robosched_add_test(physics_integration_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/validate/physics_integration_test.cpp
  LIBS robosched::sim)
target_include_directories(physics_integration_test PRIVATE ${CMAKE_CURRENT_LIST_DIR})
