# The Python module (docs/python.md): robosched._core (pybind11) and the robosched package
# around it, built into build/python (PYTHONPATH=build/python) and installed with the package.
# Debian's interpreter by default: python3-numpy, python3-pandas and python3-matplotlib live there.
if(NOT DEFINED PYTHON_EXECUTABLE AND NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(ROBOSCHED_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
set(ROBOSCHED_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the robosched Python package (relative to the prefix)")

pybind11_add_module(robosched_python MODULE
  module.cpp
  sweep_binding.cpp
  ${PROJECT_SOURCE_DIR}/experiments/src/cli_shared.cpp
  ${PROJECT_SOURCE_DIR}/experiments/src/plot_script.cpp
)
set_target_properties(robosched_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${ROBOSCHED_PYTHON_DIR}/robosched)
target_include_directories(robosched_python PRIVATE ${PROJECT_SOURCE_DIR}/experiments/src)
target_compile_definitions(robosched_python PRIVATE
  ROBOSCHED_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/experiments")
# The static libraries the module links are position-independent (they go into a shared object).
foreach(_lib behaviors scheduler sim planning sim_validation sim_physics sweep)
  set_target_properties(robosched_${_lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
target_link_libraries(robosched_python PRIVATE
  robosched::sweep robosched::sim_validation robosched::sim_physics CLI11::CLI11 robosched_options)

# The pure-Python part, copied next to _core.
set(_robosched_py_sources robosched/__init__.py)
foreach(_f IN LISTS _robosched_py_sources)
  configure_file(${_f} ${ROBOSCHED_PYTHON_DIR}/${_f} COPYONLY)
endforeach()

install(TARGETS robosched_python LIBRARY DESTINATION ${ROBOSCHED_PYTHON_INSTALL_DIR}/robosched
        COMPONENT python)
install(FILES ${_robosched_py_sources}
        DESTINATION ${ROBOSCHED_PYTHON_INSTALL_DIR}/robosched COMPONENT python)

if(ROBOSCHED_BUILD_TESTS)
  # Python tests (unittest) against the built module.
  add_test(NAME python_module
    COMMAND ${Python_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/tests -v)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600 LABELS python
    ENVIRONMENT "PYTHONPATH=${ROBOSCHED_PYTHON_DIR};ROBOSCHED_CLI=$<TARGET_FILE:robosched>;ROBOSCHED_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
