#pragma once
/// @file mesh_io.hpp
/// Small, strict readers for the collision-mesh formats that URDF files use: STL (binary and
/// ASCII) and Wavefront OBJ. Units are whatever the file uses (URDF: metres); `scale` is applied
/// per axis. Every reader throws RobotModelError naming the file and what was wrong (truncated
/// data, a malformed number, a face index out of range, a limit below exceeded).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>

#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {

/// A mesh file may be at most this large (64 MiB); refused from its size before it is read.
inline constexpr std::uint64_t kMaxMeshFileBytes = 64ULL * 1024 * 1024;
/// A line of an ASCII STL or OBJ file may be at most this long.
inline constexpr std::size_t kMaxMeshLineBytes = 64 * 1024;
/// A mesh may have at most this many triangles (after OBJ polygons are fanned).
inline constexpr std::uint64_t kMaxMeshTriangles = 2'000'000;

/// Reads a mesh file, choosing the format by extension (.stl or .obj, any case).
TriangleMesh LoadMesh(const std::string& path,
                      const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// Parses STL bytes: binary when the size matches the 84-byte header plus 50 bytes per
/// triangle, otherwise ASCII (`solid` ... `endsolid`). Identical vertices are merged.
TriangleMesh ParseStl(const std::string& bytes, const std::string& source,
                      const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// Parses Wavefront OBJ text: `v` and `f` lines (v, v/vt, v//vn, v/vt/vn; negative indices are
/// relative), polygons fanned into triangles; other statements are ignored.
TriangleMesh ParseObj(const std::string& text, const std::string& source,
                      const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace robosched::planning
