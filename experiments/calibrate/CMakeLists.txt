# robosched::calibrate: fitting the robot's timing to measurements (docs/calibration.md). Ceres
# stays inside the sources: no public header names a Ceres type.
find_package(Ceres REQUIRED)
robosched_add_library(calibrate
  src/journal_fit.cpp
)
target_link_libraries(robosched_calibrate
  PUBLIC robosched::sim
  PRIVATE robosched::sim_executor robosched::drivers Ceres::ceres fmt::fmt)
