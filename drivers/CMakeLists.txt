# robosched::drivers: robot drivers behind robosched/sim/robot_interface.hpp — the line protocol
# (docs/protocol.md), the TCP driver, the fake robot server, and plugin loading (docs/drivers.md).
robosched_add_library(drivers
  src/protocol.cpp
  src/tcp_driver.cpp
  src/fake_robot.cpp
  src/open_driver.cpp
)
# Above sim/: the drivers implement its event interface (robot_interface.hpp). JSON, threads and
# dlopen stay inside the sources (no public header needs them).
target_link_libraries(robosched_drivers
  PUBLIC robosched::sim
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
# Standalone asio (Debian libasio-dev), used only inside the sources.
target_compile_definitions(robosched_drivers PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)

# The example plugin: an in-process robot on the wall clock. It depends on the interface header
# only (no robosched library), as a lab's plugin would; see docs/drivers.md.
add_library(robosched_sim_robot_plugin MODULE examples/sim_robot_plugin.cpp)
target_include_directories(robosched_sim_robot_plugin PRIVATE
  ${PROJECT_SOURCE_DIR}/sim/include ${PROJECT_SOURCE_DIR}/behaviors/include)
target_link_libraries(robosched_sim_robot_plugin PRIVATE Eigen3::Eigen robosched_options)
set_target_properties(robosched_sim_robot_plugin PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
