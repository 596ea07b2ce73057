# Tests of the core (behaviors model, scheduler, simulator, CLI).
robosched_add_test(behaviors_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/behaviors/condition_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/behaviors/behavior_io_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/behaviors/frame_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/behaviors/random_test.cpp
  LIBS robosched::sim)
# The one JSON and CSV writers (robosched/common/), lowest layer.
robosched_add_test(writers_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/behaviors/json_writer_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/behaviors/csv_writer_test.cpp
  LIBS robosched::behaviors)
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
          ${CMAKE_CURRENT_LIST_DIR}/behaviors/flat_list_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/textbook_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/tie_rules_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/preemption_points_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/motion_timing_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/deploy_policy_test.cpp
  LIBS robosched::sim)
# The simulator engine's parts, one test file each (docs/architecture.md).
robosched_add_test(engine_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/engine/coordinator_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/deploy_order_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/event_loop_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/head_queue_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/invariant_checker_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/motion_recorder_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/observer_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/placement_adapter_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/process_context_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/switch_planner_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sim/engine/workcell_state_test.cpp
  LIBS robosched::sim)
# connect_from: where a process's first action is generalized from.
robosched_add_test(connect_from_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/connect_from_test.cpp
  LIBS robosched::sim)
robosched_add_test(invariants_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/invariants_test.cpp
  LIBS robosched::sim)
robosched_add_test(paper_table_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/paper_table_test.cpp
  LIBS robosched::sim)
# The SimPy model of the engine-scaling figures (benchmarks/python/simpy_rr.py) agrees with the
# simulator to the nanosecond.
robosched_add_test(simpy_peer_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/simpy_peer_test.cpp
  LIBS robosched::sim)
robosched_add_test(golden_trace_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/golden_trace_test.cpp
  LIBS robosched::sim)
# Byte-identical outputs of the shipped scenarios against tests/golden/reference/ (spawns the
# command line for `run` and `validate`).
robosched_add_test(reference_outputs_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/reference_outputs_test.cpp
  LIBS robosched::experiments
  CLI ROBOSCHED_CLI)
# Input limits: quoting, bounded files, duplicate YAML keys, times and lengths (lowest layer),
# and scenario files against the clock and the model (also through the robosched executable).
robosched_add_test(input_limits_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/behaviors/input_limits_test.cpp
  LIBS robosched::sim)
robosched_add_test(scenario_limits_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/scenario_limits_test.cpp
  LIBS robosched::sweep
  CLI ROBOSCHED_CLI)
# Every report kind with names that need quoting: JSON parses back, CSV rows read back (also
# sweep results through merge, read and summarize; `run` through the robosched executable).
robosched_add_test(report_roundtrip_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim/report_roundtrip_test.cpp
  LIBS robosched::sweep robosched::sim_validation
  CLI ROBOSCHED_CLI)
