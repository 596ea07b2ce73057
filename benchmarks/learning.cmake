# Benchmarks of single-shot learning. Compare BM_Segment/100000/10 with
# `/usr/bin/python3 benchmarks/segment_numpy.py` (numpy + scipy, same pipeline).
robosched_add_benchmark(learning_bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/learning_bench.cpp
  LIBS robosched::behaviors
)
