include(GoogleTest)

# robosched_add_test(NAME SOURCES ... LIBS ...): one GoogleTest executable registered with CTest.
function(robosched_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main robosched_options)
  target_compile_definitions(${name} PRIVATE ROBOSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             ROBOSCHED_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

include(${CMAKE_CURRENT_SOURCE_DIR}/core.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/learning.cmake)
# Each capability keeps its own list; a capability that is not built yet has no file.
foreach(part robot collision physics sweep validate executor)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake OPTIONAL)
endforeach()
