#pragma once
/// @file yaml_fields.hpp
/// Helpers that read YAML fields and report bad input with file, line and field.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/pose.hpp"
#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::yaml {

/// 1-based line of a node (0 when the node has no mark).
int Line(const YAML::Node& node);
/// Throws InputError at `node` for `field`.
[[noreturn]] void Fail(const std::string& source, const YAML::Node& node, const std::string& field,
                       const std::string& what);
/// Requires a map and rejects keys not in `allowed`.
void ExpectMap(const std::string& source, const YAML::Node& node, const std::string& field,
               std::initializer_list<const char*> allowed);
/// Requires a sequence.
void ExpectSequence(const std::string& source, const YAML::Node& node, const std::string& field);
/// A required child; `field` is the dotted path used in errors.
YAML::Node Required(const std::string& source, const YAML::Node& map, const char* key,
                    const std::string& field);
std::string String(const std::string& source, const YAML::Node& node, const std::string& field);
/// A finite number; NaN and infinities are refused.
double Number(const std::string& source, const YAML::Node& node, const std::string& field);
/// A finite number >= 0.
double NonNegative(const std::string& source, const YAML::Node& node, const std::string& field);
/// A finite number > 0.
double Positive(const std::string& source, const YAML::Node& node, const std::string& field);
/// A time or duration in seconds: finite, in [min_s, input::kMaxInputSeconds] (100 years), so
/// the integer nanosecond clock holds it.
double Seconds(const std::string& source, const YAML::Node& node, const std::string& field,
               double min_s = 0.0);
/// A time or duration in seconds > 0 (and at most 100 years).
double PositiveSeconds(const std::string& source, const YAML::Node& node, const std::string& field);
/// A length or coordinate in metres: finite, in [min_m, input::kMaxLengthM] (1 km).
double Metres(const std::string& source, const YAML::Node& node, const std::string& field,
              double min_m = -input::kMaxLengthM);
/// A finite number in [lo, hi]; `unit` is named in the message.
double InRange(const std::string& source, const YAML::Node& node, const std::string& field,
               double lo, double hi, std::string_view unit);
/// An integer in [-10^9, 10^9].
int Integer(const std::string& source, const YAML::Node& node, const std::string& field);
/// An integer in [lo, hi].
int IntegerInRange(const std::string& source, const YAML::Node& node, const std::string& field,
                   int lo, int hi);
bool Bool(const std::string& source, const YAML::Node& node, const std::string& field);
/// A field's dotted path for messages, spelled out only when a message needs it, so that the
/// readers of long lists do not format one per item: Field("jobs", 12, "burst_s") stands for
/// `jobs[12].burst_s`, Field("jobs", 12) for `jobs[12]`.
class Field {
 public:
  Field(const std::string& path) : path_(&path) {}  // NOLINT: every std::string path is a Field
  Field(const char* path) : list_(path), index_(kNoIndex) {}  // NOLINT: and every literal one
  Field(const char* list, std::size_t index, const char* leaf = nullptr)
      : list_(list), index_(index), leaf_(leaf) {}
  std::string str() const;

 private:
  static constexpr std::size_t kNoIndex = static_cast<std::size_t>(-1);
  const std::string* path_ = nullptr;
  const char* list_ = nullptr;
  std::size_t index_ = 0;
  const char* leaf_ = nullptr;
};

/// A scalar read without a node (a value of a FlatList): its text and 1-based line.
struct ScalarText {
  std::string_view text;
  int line = 0;
};
/// Number, Seconds and Integer on a scalar's text: the same checks and messages as on a node.
double Number(const std::string& source, ScalarText scalar, const Field& field);
double Seconds(const std::string& source, ScalarText scalar, const Field& field,
               double min_s = 0.0);
int Integer(const std::string& source, ScalarText scalar, const Field& field);
/// A list of exactly n finite numbers.
std::vector<double> Numbers(const std::string& source, const YAML::Node& node,
                            const std::string& field, std::size_t n);
/// {position: [x, y, z], orientation: [w, x, y, z]}; orientation optional (identity).
/// Coordinates are metres within +-input::kMaxLengthM. A quaternion of norm 0 is refused;
/// others are normalised.
Pose ReadPose(const std::string& source, const YAML::Node& node, const std::string& field);

/// Loads a YAML file within input::kYamlLimits (file size, line length; see LoadText).
YAML::Node LoadFile(const std::string& path);
/// Parses YAML text; `source` names it in errors. Every YAML file robosched reads comes through
/// here: text over input::kYamlLimits, syntax errors, nesting deeper than yaml-cpp's guard and a
/// key given twice in one map become InputError with the line (for a repeated key: the key's
/// path, both lines).
YAML::Node LoadText(const std::string& text, const std::string& source);

/// A top-level list read into a compact table instead of a node per value: for long lists of
/// small maps (a scenario's `jobs`, docs/scenario-format.md), where yaml-cpp's scanner and nodes
/// cost tens of microseconds per item. Each item keeps what the field readers need for their
/// messages: whether it is a map, its keys and values (text, kind) and their lines.
struct FlatList {
  enum class Kind { kScalar, kNull, kOther };  ///< kOther: a map or a sequence.
  struct Entry {
    std::string_view key;  ///< Empty for a key that is not a scalar.
    int key_line = 0;
    Kind kind = Kind::kScalar;
    ScalarText value;  ///< The value's text (kScalar) and line.
  };
  struct Item {
    int line = 0;
    bool is_map = false;
    std::size_t first = 0, count = 0;  ///< Its entries: entries[first, first + count).
  };
  int line = 0;  ///< Line of the list's value.
  bool is_sequence = false;
  std::vector<Item> items;
  std::vector<Entry> entries;

  /// The entry of `item` with key `key`, or nullptr.
  const Entry* Find(const Item& item, std::string_view key) const;
};

/// A document with one top-level list read as a FlatList.
struct ListDocument {
  /// The document. When the list was read without nodes, its value here is null (same lines).
  YAML::Node root;
  /// root[key] when the document has it.
  std::optional<FlatList> list;
};

/// The FlatList of a node (what LoadTextWithList gives when the list goes through yaml-cpp):
/// items that are not maps and values that are maps or sequences are kept as such.
FlatList ReadFlatList(const YAML::Node& node);

/// Parses YAML text like LoadText (same limits, errors and messages), reading the top-level
/// `key` as a FlatList. A list written one flow map of plain scalars per line (`  - {id: a,
/// burst_s: 1}`) is scanned directly; any other form goes through yaml-cpp's nodes. The list's
/// texts point into `text` or into `root`: keep both alive while the list is used.
ListDocument LoadTextWithList(const std::string& text, const std::string& source,
                              std::string_view key);

/// The field readers on a FlatList's items and entries, with the messages of the node versions.
/// Requires a list.
void ExpectSequence(const std::string& source, const FlatList& list, const Field& field);
/// Requires a map and rejects keys not in `allowed`.
void ExpectMap(const std::string& source, const FlatList& list, const FlatList::Item& item,
               const Field& field, std::initializer_list<const char*> allowed);
/// The entry `key` of an item; a missing or null one is refused.
const FlatList::Entry& Required(const std::string& source, const FlatList& list,
                                const FlatList::Item& item, const char* key, const Field& field);
std::string_view String(const std::string& source, const FlatList::Entry& entry,
                        const Field& field);
double Seconds(const std::string& source, const FlatList::Entry& entry, const Field& field,
               double min_s = 0.0);
int Integer(const std::string& source, const FlatList::Entry& entry, const Field& field);

}  // namespace robosched::yaml
