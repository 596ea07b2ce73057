# Benchmarks of parameter sweeps: points per second in the abstract jobs model and the
# geometric model, and the speed-up of the ordered worker pool from 1 to 2 threads.
robosched_add_benchmark(bench_sweep
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/sweep/sweep_bench.cpp
  LIBS robosched::sweep
)
