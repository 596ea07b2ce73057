# The robot model: URDF loading (urdfdom), the SRDF (TinyXML), collision meshes, kinematics and
# IK (Eigen). The behaviors layer is linked only for the input limits every reader shares
# (input_limits.hpp).
robosched_add_library(planning
  src/robot_model.cpp
  src/robot_model_urdf.cpp
  src/srdf.cpp
  src/mesh_io.cpp
  src/xml_limits.cpp
  src/inverse_kinematics.cpp
)
target_link_libraries(robosched_planning
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model fmt::fmt robosched::behaviors)
