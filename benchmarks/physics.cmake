# Benchmarks of the Bullet placement model (target: one placement, ten bodies, < 2 ms).
robosched_add_benchmark(physics_bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/physics/placement_bench.cpp
  LIBS robosched::sim_physics
)
