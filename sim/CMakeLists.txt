# robosched::sim: event engine, simulated robot and world, scenario files.
robosched_add_library(sim
  src/motion_model.cpp
  src/scenario.cpp
  src/sim_time.cpp
  src/simulator.cpp
  # The engine's parts (docs/architecture.md).
  src/engine/coordinator.cpp
  src/engine/coordinator_actions.cpp
  src/engine/event_loop.cpp
  src/engine/invariant_checker.cpp
  src/engine/motion_recorder.cpp
  src/engine/observer.cpp
  src/engine/placement_adapter.cpp
  src/engine/process_context.cpp
  src/engine/switch_planner.cpp
  src/engine/workcell_state.cpp
)
target_link_libraries(robosched_sim PUBLIC robosched::scheduler robosched::behaviors)

# The parts beside the event engine, each in its own list: physics (placement interface and
# robosched::sim_physics), planner-aware validation (robosched::sim_validation) and the real-time
# executor (robot interface and robosched::sim_executor).
include(${CMAKE_CURRENT_SOURCE_DIR}/physics.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/validate.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/executor.cmake)
