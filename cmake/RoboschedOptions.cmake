# Warning and sanitizer flags shared by every robosched target.
add_library(robosched_options INTERFACE)
target_compile_options(robosched_options INTERFACE -Wall -Wextra -Werror -Wpedantic)
if(ROBOSCHED_SANITIZE)
  # GCC's flow analysis under the sanitizers reports uninitialized reads inside libstdc++'s
  # std::function/std::regex that do not exist (a known false positive of -O2 with ASan);
  # only this build drops that one warning.
  target_compile_options(robosched_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                     -fno-sanitize-recover=all -Wno-maybe-uninitialized)
  target_link_options(robosched_options INTERFACE -fsanitize=address,undefined)
endif()
if(ROBOSCHED_FUZZ)
  # The libFuzzer build (build-fuzz/, docs/fuzzing.md): every library and target gets coverage
  # instrumentation for libFuzzer plus AddressSanitizer and UndefinedBehaviorSanitizer, and any
  # sanitizer report aborts (a finding). The fuzz executables add -fsanitize=fuzzer (its main).
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROBOSCHED_FUZZ needs clang with libFuzzer "
                        "(-DCMAKE_CXX_COMPILER=clang++); `./robosched fuzz` configures it")
  endif()
  target_compile_options(robosched_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)
  # clang 14 refuses gnu::target_clones on a gnu::noinline function (an error, not a warning;
  # the learner's vectorized segmentation pass); this build compiles it in one version.
  target_compile_options(robosched_options INTERFACE "-Dtarget_clones(...)=unused")
  target_link_options(robosched_options INTERFACE -fsanitize=address,undefined)
endif()

# robosched_add_library(NAME SOURCES ...) declares robosched::NAME with public headers in include/
# (installed to <prefix>/include by cmake/RoboschedInstall.cmake; the warning flags stay in the
# build tree).
function(robosched_add_library name)
  add_library(robosched_${name} ${ARGN})
  add_library(robosched::${name} ALIAS robosched_${name})
  target_include_directories(robosched_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(robosched_${name} PRIVATE $<BUILD_INTERFACE:robosched_options>)
endfunction()
