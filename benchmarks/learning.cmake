# Benchmarks of single-shot learning.
