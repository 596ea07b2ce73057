# robosched_add_benchmark(NAME SOURCES ... LIBS ...): one Google Benchmark executable.
function(robosched_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark robosched_options)
  target_compile_definitions(${name} PRIVATE ROBOSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_property(GLOBAL APPEND PROPERTY ROBOSCHED_BENCHMARKS ${name})
endfunction()

include(${CMAKE_CURRENT_SOURCE_DIR}/core.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/learning.cmake)
# Each capability keeps its own list.
foreach(part robot collision physics sweep drivers)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
endforeach()
