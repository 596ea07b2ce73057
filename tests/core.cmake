# Tests of the core (behaviors model, scheduler, simulator, CLI).
robosched_add_test(behaviors_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/behaviors/condition_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/behaviors/behavior_io_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/behaviors/frame_test.cpp
  LIBS robosched::sim)
robosched_add_test(scheduler_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/scheduler/status_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/scheduler/policy_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/scheduler/kernel_test.cpp
  LIBS robosched::sim)
robosched_add_test(sim_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/event_queue_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/simulator_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/scenario_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/textbook_test.cpp
  LIBS robosched::sim)
robosched_add_test(invariants_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/invariants_test.cpp
  LIBS robosched::sim)
robosched_add_test(paper_table_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/paper_table_test.cpp
  LIBS robosched::sim)
robosched_add_test(golden_trace_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/golden_trace_test.cpp
  LIBS robosched::sim)
# Input limits: quoting, bounded files, duplicate YAML keys, times and lengths (lowest layer),
# and scenario files against the clock and the model (also through the robosched executable).
robosched_add_test(input_limits_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/behaviors/input_limits_test.cpp
  LIBS robosched::sim)
robosched_add_test(scenario_limits_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/scenario_limits_test.cpp
  LIBS robosched::sweep)
target_compile_definitions(scenario_limits_test PRIVATE ROBOSCHED_CLI="$<TARGET_FILE:robosched>")
add_dependencies(scenario_limits_test robosched)
