# Sources of single-shot learning, added to robosched_behaviors.
set(ROBOSCHED_LEARNING_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/learning/demo_generator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/learning/demo_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/learning/demonstration_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/learning/generalization.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/learning/learner.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/learning/segmentation.cpp
)
target_sources(robosched_behaviors PRIVATE ${ROBOSCHED_LEARNING_SOURCES})
# Segmentation must equal its scalar reference bit for bit: no FMA contraction (whatever -march
# a user adds). -fno-math-errno only lets std::sqrt vectorize; it changes no result.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/learning/segmentation.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
