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
