# Robot drivers: the line protocol, the TCP driver against the fake robot and hostile peers,
# plugin loading, and the fake-robot command.
set(_drivers_tests ${CMAKE_CURRENT_LIST_DIR}/drivers)
foreach(name protocol tcp_driver hostile_peer plugin fake_robot_cli)
  robosched_add_test(drivers_${name}_test
    SOURCES ${_drivers_tests}/${name}_test.cpp
    LIBS robosched::drivers nlohmann_json::nlohmann_json
    DEFINES ASIO_STANDALONE ASIO_NO_DEPRECATED)
endforeach()

# Plugins that must be refused: no symbols, a wrong ABI version, a null driver.
foreach(variant no_symbols abi_mismatch null_driver)
  add_library(drivers_bad_plugin_${variant} MODULE ${_drivers_tests}/bad_plugin.cpp)
  string(TOUPPER ${variant} _define)
  target_compile_definitions(drivers_bad_plugin_${variant} PRIVATE BAD_PLUGIN_${_define})
  target_include_directories(drivers_bad_plugin_${variant} PRIVATE
    ${PROJECT_SOURCE_DIR}/sim/include ${PROJECT_SOURCE_DIR}/behaviors/include)
  target_link_libraries(drivers_bad_plugin_${variant} PRIVATE Eigen3::Eigen robosched_options)
endforeach()
target_compile_definitions(drivers_plugin_test PRIVATE
  SIM_ROBOT_PLUGIN="$<TARGET_FILE:robosched_sim_robot_plugin>"
  NO_SYMBOLS_PLUGIN="$<TARGET_FILE:drivers_bad_plugin_no_symbols>"
  ABI_MISMATCH_PLUGIN="$<TARGET_FILE:drivers_bad_plugin_abi_mismatch>"
  NULL_DRIVER_PLUGIN="$<TARGET_FILE:drivers_bad_plugin_null_driver>")
add_dependencies(drivers_plugin_test robosched_sim_robot_plugin drivers_bad_plugin_no_symbols
  drivers_bad_plugin_abi_mismatch drivers_bad_plugin_null_driver)

target_compile_definitions(drivers_fake_robot_cli_test PRIVATE
  ROBOSCHED_CLI="$<TARGET_FILE:robosched>")
add_dependencies(drivers_fake_robot_cli_test robosched)
