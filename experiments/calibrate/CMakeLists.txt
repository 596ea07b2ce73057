# robosched::calibrate: fitting scenario parameters (speeds, gripper times, deploy poses) to
# measured runs (docs/calibration.md). Ceres Solver does the bounded least squares; it stays
# PRIVATE: no Ceres type in a public header. The calibrate command of the CLI only parses
# arguments and calls it.
find_package(Ceres REQUIRED)
robosched_add_library(calibrate
  src/fit.cpp
  src/measured.cpp
  src/output.cpp
  src/parameters.cpp
)
target_link_libraries(robosched_calibrate
  PUBLIC robosched::sim
  PRIVATE Ceres::ceres fmt::fmt nlohmann_json::nlohmann_json)
