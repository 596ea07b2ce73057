# Collision checking (FCL) and joint-space replanning (OMPL). Both stay PRIVATE: no FCL or
# OMPL type appears in a public header.
target_sources(robosched_planning PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/allowed_collision_matrix.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/collision_scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/collision_world.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/continuous_check.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/scene_hash.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/shape_bounds.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/joint_planner.cpp
)
# OMPL_INCLUDE_DIRS lists /usr/include, which as a plain -I breaks #include_next: drop it.
set(_robosched_ompl_includes ${OMPL_INCLUDE_DIRS})
list(REMOVE_ITEM _robosched_ompl_includes /usr/include /usr/include/)
target_include_directories(robosched_planning SYSTEM PRIVATE ${_robosched_ompl_includes})
target_link_libraries(robosched_planning PRIVATE fcl ${OMPL_LIBRARIES})
