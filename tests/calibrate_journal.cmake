# Fitting the robot's timing from executor journals (robosched::calibrate) against the fake
# robot's hidden time model.
robosched_add_test(journal_fit_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/calibrate/journal_fit_test.cpp
  LIBS robosched::calibrate robosched::drivers robosched::sim nlohmann_json::nlohmann_json
  CLI ROBOSCHED_CLI
  DEFINES ASIO_STANDALONE ASIO_NO_DEPRECATED)
