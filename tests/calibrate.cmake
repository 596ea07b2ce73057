# Tests of calibration: the measured-runs CSV, the parameter registry, the fit (recovering hidden
# parameters, determinism), `extends:` in scenario files, and the calibrate command end to end.
robosched_add_test(calibrate_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/calibrate/calibrate_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/calibrate/extends_test.cpp
  LIBS robosched::calibrate
)
robosched_add_test(calibrate_cli_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/calibrate/calibrate_cli_test.cpp
  LIBS robosched::calibrate
  CLI ROBOSCHED_CALIBRATE_CLI
)
# The shipped calibrated paper scenarios meet the calibration targets (median deviation, RR
# switch counts).
robosched_add_test(calibrated_table_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/calibrate/calibrated_table_test.cpp
  LIBS robosched::experiments)
