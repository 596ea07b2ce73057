# ctest -R package_outside_project: install the build tree into a fresh prefix, configure and
# build experiments/examples/api against it as an outside project (find_package(robosched
# COMPONENTS scheduler sim)), run it, and require the CLI's total_s and switch count. Also checks
# that each component can be found and linked on its own, that the README's C++ listing is that
# main.cpp, and reads the installed pkg-config file.
# Arguments (-D): BUILD_DIR, SOURCE_DIR, WORK_DIR, CLI, EXPECTED_VERSION.
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR CLI EXPECTED_VERSION)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "outside_project.cmake: -D${v}=... missing")
  endif()
endforeach()

function(run_checked what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

# The README's "Use it from C++" listing is the example's main.cpp, as built here.
file(READ ${SOURCE_DIR}/README.md readme)
file(READ ${SOURCE_DIR}/experiments/examples/api/main.cpp example_source)
string(FIND "${readme}" "## Use it from C++" at)
string(SUBSTRING "${readme}" ${at} -1 section)
string(FIND "${section}" "```cpp\n" begin)
if(at EQUAL -1 OR begin EQUAL -1)
  message(FATAL_ERROR "README.md has no ```cpp listing under 'Use it from C++'")
endif()
math(EXPR begin "${begin} + 7")
string(SUBSTRING "${section}" ${begin} -1 listing)
string(FIND "${listing}" "\n```\n" end)
math(EXPR end "${end} + 1")
string(SUBSTRING "${listing}" 0 ${end} listing)
if(NOT listing STREQUAL example_source)
  message(FATAL_ERROR "README.md's C++ listing differs from experiments/examples/api/main.cpp")
endif()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run_checked("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix}
            --component robosched)

file(GLOB installed_libs ${prefix}/lib*/librobosched_*.a)
list(LENGTH installed_libs n_libs)
if(n_libs LESS 8)
  message(FATAL_ERROR "expected the 8 robosched libraries in ${prefix}, found: ${installed_libs}")
endif()
# The event engine's components must not need the planning, physics or MPI libraries.
foreach(c behaviors scheduler sim)
  file(GLOB targets_file ${prefix}/lib*/cmake/robosched/robosched-${c}-targets.cmake)
  file(STRINGS "${targets_file}" links REGEX "INTERFACE_LINK_LIBRARIES")
  if(NOT c STREQUAL "behaviors" AND NOT links)
    message(FATAL_ERROR "${targets_file} has no INTERFACE_LINK_LIBRARIES")
  endif()
  string(TOLOWER "${links}" links)
  foreach(lib ompl fcl bullet mpi urdfdom planning)
    string(FIND "${links}" "${lib}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "robosched::${c} links ${lib}: ${links}")
    endif()
  endforeach()
endforeach()

# Every component on its own: find_package(robosched COMPONENTS <c>) finds what it links (its
# dependencies' packages and the robosched components it pulls in), and a target using it
# generates (a missing imported target is an error there).
set(components_dir ${WORK_DIR}/components)
set(components_list "")
foreach(c behaviors scheduler sim planning sim_validation sim_physics sim_executor drivers)
  file(WRITE ${components_dir}/${c}/CMakeLists.txt
       "find_package(robosched REQUIRED COMPONENTS ${c})\n"
       "add_library(uses_${c} STATIC ../use.cpp)\n"
       "target_link_libraries(uses_${c} PRIVATE robosched::${c})\n")
  string(APPEND components_list "add_subdirectory(${c})\n")
endforeach()
file(WRITE ${components_dir}/use.cpp "int robosched_component_use() { return 0; }\n")
file(WRITE ${components_dir}/CMakeLists.txt
     "cmake_minimum_required(VERSION 3.22)\nproject(robosched_components LANGUAGES CXX)\n"
     "${components_list}")
run_checked("configure a project per component" ${CMAKE_COMMAND} -S ${components_dir}
            -B ${components_dir}/build -G Ninja -DCMAKE_PREFIX_PATH=${prefix})

run_checked("configure the example" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/experiments/examples/api
            -B ${WORK_DIR}/build -G Ninja -DCMAKE_BUILD_TYPE=Release
            -DCMAKE_PREFIX_PATH=${prefix})
run_checked("build the example" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
set(scenario ${SOURCE_DIR}/experiments/scenarios/paper_setting1.yaml)
run_checked("run the example" ${WORK_DIR}/build/robosched_api_example ${scenario})
set(example_out "${last_output}")
message(STATUS "example:\n${example_out}")

run_checked("robosched run" ${CLI} run ${scenario} --scheduler sjf --format json)
string(JSON total GET "${last_output}" total_s)
string(JSON switches GET "${last_output}" context_switches)
foreach(line "total_s ${total}" "switches ${switches}")
  string(FIND "${example_out}" "\n${line}\n" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the example's output lacks '${line}' (the CLI's value):\n${example_out}")
  endif()
endforeach()

# pkg-config: the core's flags from the installed robosched.pc.
find_program(PKG_CONFIG pkg-config)
if(PKG_CONFIG)
  file(GLOB pc_dir ${prefix}/lib*/pkgconfig)
  set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
  run_checked("pkg-config" ${PKG_CONFIG} --modversion robosched)
  string(STRIP "${last_output}" pc_version)
  if(NOT pc_version VERSION_EQUAL EXPECTED_VERSION)
    message(FATAL_ERROR "robosched.pc says version ${pc_version}, expected ${EXPECTED_VERSION}")
  endif()
  run_checked("pkg-config --cflags --libs" ${PKG_CONFIG} --cflags --libs robosched)
  # Relocatable: the flags point into this prefix wherever it is.
  string(REGEX MATCH "-I([^ \n]*)" _ "${last_output}")
  set(inc "${CMAKE_MATCH_1}")
  string(REGEX MATCH "-L([^ \n]*)" _ "${last_output}")
  set(libdir "${CMAKE_MATCH_1}")
  if(NOT EXISTS "${inc}/robosched/version.hpp" OR NOT EXISTS "${libdir}/librobosched_sim.a"
     OR NOT last_output MATCHES "-lrobosched_sim")
    message(FATAL_ERROR "pkg-config flags do not point into ${prefix}: ${last_output}")
  endif()
endif()
