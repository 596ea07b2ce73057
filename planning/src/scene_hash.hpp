#pragma once
/// @file scene_hash.hpp
/// Internal to robosched::planning: the hash behind CollisionScene::GeometryHash.

#include <cstdint>

namespace robosched::planning::collision {

class CollisionWorld;

/// FNV-1a over everything that decides query results: robot (name, dof, link bodies, joints,
/// TCP), base pose, options, obstacles in id order (tables marked), the held object with the
/// bodies it ignores, and the explicitly allowed pairs by name. Independent of build order.
std::uint64_t SceneHash(const CollisionWorld& world);

}  // namespace robosched::planning::collision
