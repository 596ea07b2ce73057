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
          ${CMAKE_CURRENT_LIST_DIR}/scheduler/kernel_differential_test.cpp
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
