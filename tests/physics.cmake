# Tests of the placement models (keep-pose default, Bullet) and the deploy-slot chooser.
robosched_add_test(physics_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/physics/placement_test.cpp
  LIBS robosched::sim_physics)
# Unstable placements as scheduler events (fail, retry, continue) and stacking in deploy slots.
robosched_add_test(placement_policy_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/physics/placement_policy_test.cpp
  LIBS robosched::sim_physics)
