# Install rules and the exported CMake package (find_package(robosched COMPONENTS ...)), the
# generated version header and the core's pkg-config file. Included at the end of the top-level
# CMakeLists.txt, once every library exists. docs/library.md describes the installed layout.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- version header (the number comes from project(robosched VERSION ...)) ------------------
set(ROBOSCHED_GENERATED_INCLUDE_DIR ${PROJECT_BINARY_DIR}/generated/include)
configure_file(${CMAKE_CURRENT_LIST_DIR}/version.hpp.in
               ${ROBOSCHED_GENERATED_INCLUDE_DIR}/robosched/version.hpp @ONLY)
target_include_directories(robosched_behaviors PUBLIC
  $<BUILD_INTERFACE:${ROBOSCHED_GENERATED_INCLUDE_DIR}>)
install(FILES ${ROBOSCHED_GENERATED_INCLUDE_DIR}/robosched/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/robosched COMPONENT robosched)

# ---- libraries: one export set per component ---------------------------------------------------
# component -> (targets, folder whose include/ it installs)
set(ROBOSCHED_PACKAGE_COMPONENTS behaviors scheduler sim planning sim_validation sim_physics
                                 sim_executor drivers)
foreach(_c IN LISTS ROBOSCHED_PACKAGE_COMPONENTS)
  set_target_properties(robosched_${_c} PROPERTIES EXPORT_NAME ${_c})
  install(TARGETS robosched_${_c} EXPORT robosched-${_c}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT robosched
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT robosched
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT robosched-${_c}-targets NAMESPACE robosched::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/robosched COMPONENT robosched)
endforeach()
# Public headers: sim_validation, sim_physics and sim_executor share sim/include.
foreach(_dir behaviors scheduler sim planning drivers)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_dir}/include/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT robosched)
endforeach()

# ---- package config and version files -----------------------------------------------------
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/robosched-config.cmake.in
  ${PROJECT_BINARY_DIR}/package/robosched-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/robosched)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/robosched-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/robosched-config.cmake
              ${PROJECT_BINARY_DIR}/package/robosched-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/robosched COMPONENT robosched)

# ---- pkg-config for the core (behaviors, scheduler, sim) ----------------------------------
file(RELATIVE_PATH ROBOSCHED_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${CMAKE_CURRENT_LIST_DIR}/robosched.pc.in ${PROJECT_BINARY_DIR}/package/robosched.pc
               @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/package/robosched.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT robosched)
