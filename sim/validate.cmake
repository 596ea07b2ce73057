# Planner-aware validation and the robot-timed motion model: the simulator's only use of the
# planning layer.
target_sources(robosched_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/validation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/robot_motion.cpp
)
target_link_libraries(robosched_sim PUBLIC robosched::planning)
