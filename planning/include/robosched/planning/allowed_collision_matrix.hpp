#pragma once
/// @file allowed_collision_matrix.hpp
/// Which pairs of bodies are never checked for collision, over dense body indices (MoveIt's
/// allowed-collision matrix). Each entry is a body name; indices are handed out in the order
/// names are first seen and never change, so a name can be allowed against another before
/// either body exists (an SRDF file read before the obstacles are added).
///
/// A pair is allowed for one of two reasons, kept apart:
/// * default: derived by the collision scene from the robot (adjacent links, the tool and
///   its link, static links on a table, the held object and the gripper); the scene sets and
///   clears these as bodies come and go;
/// * explicit: given by the user or a robot description (AllowCollision, a future SRDF
///   `disable_collisions`); only these are removed by Disallow.

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace robosched::planning {

class AllowedCollisionMatrix {
 public:
  /// Index of `name`, adding an entry for a new name. Throws std::invalid_argument on an
  /// empty name.
  int Add(const std::string& name);
  /// Index of `name`, -1 when it has no entry.
  int Find(const std::string& name) const;
  int size() const { return static_cast<int>(names_.size()); }
  const std::string& name(int index) const;  ///< Throws std::out_of_range.

  /// Explicit pairs, by name (entries are added) or index. Throws std::invalid_argument on a
  /// pair of one body with itself.
  void Allow(const std::string& a, const std::string& b);
  void Allow(int a, int b);
  /// Removes an explicit pair; default pairs stay. Unknown names: no-op.
  void Disallow(const std::string& a, const std::string& b);
  void Disallow(int a, int b);

  /// Default pairs (set by the collision scene).
  void SetDefault(int a, int b, bool allowed);
  /// Clears every default pair of entry `a` (its body left the scene).
  void ClearDefaults(int a);

  /// Default or explicit. Out-of-range or equal indices: false.
  bool IsAllowed(int a, int b) const {
    return a != b && a >= 0 && b >= 0 && a < size() && b < size() && bits_[Cell(a, b)] != 0;
  }
  bool IsAllowed(const std::string& a, const std::string& b) const;
  bool IsExplicitlyAllowed(int a, int b) const;

  /// Allowed pairs by name, each (smaller name, larger name), sorted: every allowed pair, or
  /// the explicit ones only.
  std::vector<std::pair<std::string, std::string>> AllowedPairs() const;
  std::vector<std::pair<std::string, std::string>> ExplicitPairs() const;

 private:
  static constexpr std::uint8_t kDefault = 1, kExplicit = 2;
  std::size_t Cell(int a, int b) const {
    return static_cast<std::size_t>(a) * names_.size() + static_cast<std::size_t>(b);
  }
  void Set(int a, int b, std::uint8_t bit, bool on);
  std::vector<std::pair<std::string, std::string>> Pairs(std::uint8_t mask) const;

  std::vector<std::string> names_;
  std::map<std::string, int, std::less<>> index_;
  std::vector<std::uint8_t> bits_;  ///< size() x size(), symmetric.
};

}  // namespace robosched::planning
