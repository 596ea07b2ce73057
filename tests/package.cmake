# The installed package: an outside project builds against it (docs/library.md).
# (Not in the sanitizer build: its libraries need the sanitizer runtime an outside project lacks.)
if(ROBOSCHED_SANITIZE)
  return()
endif()
add_test(NAME package_outside_project
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_outside_project
          -DCLI=$<TARGET_FILE:robosched> -DEXPECTED_VERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_LIST_DIR}/package/outside_project.cmake)
set_tests_properties(package_outside_project PROPERTIES TIMEOUT 300 LABELS package)
