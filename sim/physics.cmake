# Physics: the placement model interface (keep-pose default) and its Bullet implementation.
#
# find_package(Bullet) (top level) gives BULLET_INCLUDE_DIRS relative to BULLET_ROOT_DIR and
# BULLET_LIBRARIES naming the single-precision libraries. Debian's libbullet-dev ships both
# builds: bullet.pc (float) and bullet-float64.pc (-DBT_USE_DOUBLE_PRECISION, *-float64 libs).
# robosched works in doubles, so it links the float64 libraries and defines
# BT_USE_DOUBLE_PRECISION to match (a mismatch changes btScalar and breaks the ABI; a
# static_assert in bullet_placement.cpp checks it). Everything is PRIVATE: no Bullet header or
# definition reaches users of robosched::sim.
#
# The placement interface, the deploy-slot chooser and the options stay in robosched::sim; the
# Bullet model (BulletPlacementModel) is robosched::sim_physics, so that users of the event
# engine alone need no Bullet.
target_sources(robosched_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/placement.cpp
)
robosched_add_library(sim_physics src/bullet_placement.cpp)
target_link_libraries(robosched_sim_physics PUBLIC robosched::sim PRIVATE fmt::fmt)

set(_robosched_bullet_libs)
foreach(_lib LinearMath BulletCollision BulletDynamics)
  find_library(ROBOSCHED_BULLET_${_lib}_F64 NAMES ${_lib}-float64
               HINTS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS} REQUIRED)
  list(APPEND _robosched_bullet_libs ${ROBOSCHED_BULLET_${_lib}_F64})
endforeach()
# Link order: dependents first.
list(REVERSE _robosched_bullet_libs)

set(_robosched_bullet_includes)
foreach(_dir ${BULLET_INCLUDE_DIRS})
  if(IS_ABSOLUTE ${_dir})
    list(APPEND _robosched_bullet_includes ${_dir})
  else()
    list(APPEND _robosched_bullet_includes ${BULLET_ROOT_DIR}/${_dir})
  endif()
endforeach()

target_include_directories(robosched_sim_physics SYSTEM PRIVATE ${_robosched_bullet_includes})
target_compile_definitions(robosched_sim_physics PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(robosched_sim_physics PRIVATE ${_robosched_bullet_libs})
