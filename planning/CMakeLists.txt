# robosched::planning: URDF robot model (urdfdom), kinematics and IK (Eigen), collision scene
# (FCL) and joint-space replanning (OMPL). Nothing here depends on the scheduler or the
# simulator; the simulator reaches planning only through its MotionModel seam.
include(${CMAKE_CURRENT_SOURCE_DIR}/robot.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/collision.cmake)
