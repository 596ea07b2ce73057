# robosched::behaviors: resources, conditions, Mealy-machine behaviors, frames and their files.
robosched_add_library(behaviors
  src/behavior.cpp
  src/behavior_io.cpp
  src/common/allocator_tuning.cpp
  src/common/csv_writer.cpp
  src/common/json_writer.cpp
  src/condition.cpp
  src/frame.cpp
  src/input_limits.cpp
  src/object_io.cpp
  src/pose.cpp
  src/resource.cpp
  src/trajectory.cpp
  src/yaml_error.cpp
  src/yaml_fields.cpp
)
# PUBLIC: public headers include them (pose.hpp Eigen, yaml_fields.hpp yaml-cpp, whose helpers
# take YAML::Node; robosched/common/json_writer.hpp builds reports as nlohmann documents).
target_link_libraries(robosched_behaviors PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt
                                             nlohmann_json::nlohmann_json)

# Single-shot learning (segmentation, frames, generalization) lives in its own list.
include(${CMAKE_CURRENT_SOURCE_DIR}/learning.cmake)
