# Benchmarks of the core.
robosched_add_benchmark(bench_core SOURCES core_bench.cpp LIBS robosched::sim)
