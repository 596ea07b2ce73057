# Tests of collision checking and joint-space replanning (planning/collision.cmake).
robosched_add_test(collision_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planning/collision_acm_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/planning/collision_hash_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/planning/collision_motion_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/planning/collision_shape_bounds_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/planning/collision_world_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/planning/joint_planner_test.cpp
  LIBS robosched::planning robosched::behaviors)
