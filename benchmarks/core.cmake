# Benchmarks of the core.
