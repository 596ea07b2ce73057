# Collision checking and joint-space replanning (planning/collision.cmake).
robosched_add_benchmark(collision_bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/planning/collision_bench.cpp
  LIBS robosched::planning robosched::behaviors
)
