# Planner-aware validation and the robot-timed motion model: the simulator's only use of the
# planning layer, in their own library robosched::sim_validation (robosched::sim itself needs no
# planning library).
add_library(robosched_sim_validation
  ${CMAKE_CURRENT_LIST_DIR}/src/validation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/robot_motion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/workcell_robot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/layout_warnings.cpp
)
add_library(robosched::sim_validation ALIAS robosched_sim_validation)
target_link_libraries(robosched_sim_validation
  PUBLIC robosched::sim robosched::planning
  PRIVATE fmt::fmt $<BUILD_INTERFACE:robosched_options>)
