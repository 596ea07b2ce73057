# robosched::sim: event engine, simulated robot and world, scenario files.
robosched_add_library(sim
  src/motion_model.cpp
  src/scenario.cpp
  src/sim_time.cpp
  src/simulator.cpp
)
target_link_libraries(robosched_sim PUBLIC robosched::scheduler robosched::behaviors)

# Physics (Bullet placement) and the real-time executor add their sources here.
foreach(part physics validate executor)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake OPTIONAL)
endforeach()
