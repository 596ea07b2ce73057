include(GoogleTest)

# The workplace's shared folder with third-party robot descriptions (never copied into the
# repository): next to the checkout, or where this machine keeps it. Tests that need it skip
# with a message when it is absent.
set(ROBOSCHED_SHARED_DIR "" CACHE PATH "Folder holding robots/ (third-party URDFs for tests)")
if(NOT ROBOSCHED_SHARED_DIR)
  foreach(candidate "${PROJECT_SOURCE_DIR}/../shared" "/work/shared")
    if(EXISTS "${candidate}/robots")
      get_filename_component(ROBOSCHED_SHARED_DIR "${candidate}" ABSOLUTE)
      break()
    endif()
  endforeach()
endif()

# robosched_add_test(NAME SOURCES ... LIBS ... [DEFINES ...] [CLI MACRO]): one GoogleTest
# executable registered with CTest, compiled with DEFINES. CLI MACRO: the test drives the
# robosched executable, built first, whose path it gets as the string MACRO.
function(robosched_add_test name)
  cmake_parse_arguments(ARG "" "CLI" "SOURCES;LIBS;DEFINES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(ARG_DEFINES)
    target_compile_definitions(${name} PRIVATE ${ARG_DEFINES})
  endif()
  if(ARG_CLI)
    target_compile_definitions(${name} PRIVATE ${ARG_CLI}="$<TARGET_FILE:robosched>")
    add_dependencies(${name} robosched)
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main robosched_options)
  # Tests include their shared helpers as "support/..." (and neighbours by their folder).
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ROBOSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             ROBOSCHED_SHARED_DIR="${ROBOSCHED_SHARED_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

include(${CMAKE_CURRENT_SOURCE_DIR}/core.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/learning.cmake)
# Each capability keeps its own list.
foreach(part robot collision physics sweep validate executor drivers calibrate calibrate_journal)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)
# The installed package; the plot commands.
include(${CMAKE_CURRENT_SOURCE_DIR}/package.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/plot.cmake)
