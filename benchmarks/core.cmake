# Benchmarks of the core.
robosched_add_benchmark(bench_core SOURCES core_bench.cpp LIBS robosched::sim)
# How the engine scales with the number of abstract jobs, beside a bare heap loop.
robosched_add_benchmark(bench_scaling SOURCES scaling_bench.cpp LIBS robosched::sim)
# Refusing hostile input (long lines, depth bombs) and the cost of the checks on good files.
robosched_add_benchmark(bench_input_limits SOURCES input_limits_bench.cpp
                        LIBS robosched::sim robosched::planning)
