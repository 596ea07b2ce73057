# The robot model: URDF loading (urdfdom), collision meshes, kinematics and IK (Eigen).
robosched_add_library(planning
  src/robot_model.cpp
  src/mesh_io.cpp
  src/inverse_kinematics.cpp
)
target_link_libraries(robosched_planning
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model fmt::fmt)
