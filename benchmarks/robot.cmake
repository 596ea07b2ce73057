# Robot model: forward kinematics, Jacobian, IK.
robosched_add_benchmark(robot_bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planning/robot_bench.cpp
  LIBS robosched::planning robosched::behaviors
)
