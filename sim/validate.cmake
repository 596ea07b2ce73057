# Planner-aware validation and the robot-timed motion model: the simulator's only use of the
# planning layer, in their own library robosched::sim_validation (robosched::sim itself needs no
# planning library).
# robosched::planning is PUBLIC: validation.hpp and robot_motion.hpp take its RobotModel.
robosched_add_library(sim_validation src/validation.cpp src/robot_motion.cpp)
target_link_libraries(robosched_sim_validation
  PUBLIC robosched::sim robosched::planning PRIVATE fmt::fmt)
