#pragma once
/// @file object_io.hpp
/// Scene objects in YAML, shared by scenario and demonstration scene files:
///   - id: cube_red
///     type: cube
///     size: [0.05, 0.05, 0.05]          # metres (box extents)
///     pose: {position: [x, y, z], orientation: [qw, qx, qy, qz]}
///     features: {color: red}

#include <string>
#include <vector>

#include "robosched/behaviors/resource.hpp"

namespace YAML {
class Node;
}

namespace robosched {

/// Parses one scene object; `field` is its path in the file, e.g. "objects[2]".
/// Extra keys in `extra_keys` are tolerated (the caller reads them).
Resource ParseObject(const YAML::Node& node, const std::string& source, const std::string& field,
                     const std::vector<std::string>& extra_keys = {});
/// Parses a list of scene objects and rejects duplicate ids.
std::vector<Resource> ParseObjects(const YAML::Node& node, const std::string& source,
                                   const std::string& field);

}  // namespace robosched
