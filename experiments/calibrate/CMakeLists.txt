# robosched::calibrate: fitting scenario parameters (speeds, gripper times, deploy poses) to
# measured runs and to executor journals (docs/calibration.md). Ceres Solver does the bounded
# least squares; it stays PRIVATE: no Ceres type in a public header. The calibrate commands of
# the CLI only parse arguments and call it.
find_package(Ceres REQUIRED)
robosched_add_library(calibrate
  src/fit.cpp
  src/journal_fit.cpp
  src/measured.cpp
  src/output.cpp
  src/parameters.cpp
)
target_link_libraries(robosched_calibrate
  PUBLIC robosched::sim
  PRIVATE robosched::sim_executor robosched::drivers Ceres::ceres fmt::fmt
          nlohmann_json::nlohmann_json)
