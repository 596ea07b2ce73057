# Robot drivers: command->event round trip over loopback (TCP driver <-> in-process fake robot),
# and the line protocol's encode/decode and the driver's event intake rates.
robosched_add_benchmark(bench_drivers
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/drivers/drivers_bench.cpp
  LIBS robosched::drivers
)
target_compile_definitions(bench_drivers PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
