#include "robosched/behaviors/yaml_fields.hpp"

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>

#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

namespace robosched::yaml {

int Line(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

void Fail(const std::string& source, const YAML::Node& node, const std::string& field,
          const std::string& what) {
  throw InputError(source, Line(node), field, what);
}

std::string Field::str() const {
  if (path_ != nullptr) return *path_;
  if (index_ == kNoIndex) return list_;
  std::string s = fmt::format("{}[{}]", list_, index_);
  if (leaf_ != nullptr) {
    s += '.';
    s += leaf_;
  }
  return s;
}

namespace {

/// Refuses `key` of a map at `field` unless it is in `allowed`.
void CheckKey(const std::string& source, std::string_view key, int line, const Field& field,
              std::initializer_list<const char*> allowed) {
  for (const char* a : allowed) {
    if (key == a) return;
  }
  std::string path = field.str();
  if (!path.empty()) path += '.';
  path += key;
  std::vector<std::string> names(allowed.begin(), allowed.end());
  throw InputError(source, line, path,
                   fmt::format("unknown field; expected one of: {}", fmt::join(names, ", ")));
}

}  // namespace

void ExpectMap(const std::string& source, const YAML::Node& node, const std::string& field,
               std::initializer_list<const char*> allowed) {
  if (!node.IsMap()) Fail(source, node, field, "expected a map");
  for (const auto& kv : node) CheckKey(source, kv.first.Scalar(), Line(kv.first), field, allowed);
}

void ExpectSequence(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) Fail(source, node, field, "expected a list");
}

YAML::Node Required(const std::string& source, const YAML::Node& map, const char* key,
                    const std::string& field) {
  YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) Fail(source, map, field, "missing required field");
  return n;
}

std::string String(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) Fail(source, node, field, "expected a string");
  return node.Scalar();
}

namespace {

/// `-?D+(.D+)?([eE][+-]?D+)?` (D a decimal digit) into `out`: what most numbers in files look
/// like, read with std::from_chars. Like the stream read it stands in for, it rounds to nearest
/// (both are correctly rounded). False for any other text, and for values out of range.
bool ParseDecimal(std::string_view s, double* out) {
  std::size_t i = 0;
  auto digits = [&] {
    const std::size_t b = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i > b;
  };
  if (i < s.size() && s[i] == '-') ++i;
  if (!digits()) return false;
  if (i < s.size() && s[i] == '.') {
    ++i;
    if (!digits()) return false;
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (!digits()) return false;
  }
  if (i != s.size()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

double Number(const std::string& source, ScalarText scalar, const Field& field) {
  const std::string_view s = scalar.text;
  double v = 0.0;
  if (!ParseDecimal(s, &v)) {
    std::istringstream in{std::string(s)};
    in.imbue(std::locale::classic());
    in >> v;
    if (in.fail() || !in.eof()) {
      std::string lower(s);
      for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (lower == ".nan" || lower == "nan" || lower == ".inf" || lower == "-.inf" ||
          lower == "inf") {
        throw InputError(source, scalar.line, field.str(),
                         fmt::format("expected a finite number, got {}", input::Quote(s)));
      }
      throw InputError(source, scalar.line, field.str(),
                       fmt::format("expected a number, got {}", input::Quote(s)));
    }
  }
  if (!std::isfinite(v)) {
    throw InputError(source, scalar.line, field.str(),
                     fmt::format("expected a finite number, got {}", input::Quote(s)));
  }
  return v;
}

double Seconds(const std::string& source, ScalarText scalar, const Field& field, double min_s) {
  const double v = Number(source, scalar, field);
  // What CheckSeconds accepts (a finite v within [min_s, 100 years] always fits the clock),
  // without spelling out the field; anything else goes to it for the message.
  if (v >= min_s && std::abs(v) <= input::kMaxInputSeconds) return v;
  return input::CheckSeconds(v, source, scalar.line, field.str(), min_s);
}

int Integer(const std::string& source, ScalarText scalar, const Field& field) {
  const double v = Number(source, scalar, field);
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    throw InputError(
        source, scalar.line, field.str(),
        fmt::format("expected an integer in [-1e9, 1e9], got {}", input::Quote(scalar.text)));
  }
  return static_cast<int>(v);
}

double Number(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) Fail(source, node, field, "expected a number");
  return Number(source, ScalarText{node.Scalar(), Line(node)}, field);
}

double NonNegative(const std::string& source, const YAML::Node& node, const std::string& field) {
  const double v = Number(source, node, field);
  if (v < 0.0) Fail(source, node, field, fmt::format("expected a number >= 0, got {}", v));
  return v;
}

double Positive(const std::string& source, const YAML::Node& node, const std::string& field) {
  const double v = Number(source, node, field);
  if (!(v > 0.0)) Fail(source, node, field, fmt::format("expected a number > 0, got {}", v));
  return v;
}

double Seconds(const std::string& source, const YAML::Node& node, const std::string& field,
               double min_s) {
  if (!node.IsScalar()) Fail(source, node, field, "expected a number");
  return Seconds(source, ScalarText{node.Scalar(), Line(node)}, field, min_s);
}

double PositiveSeconds(const std::string& source, const YAML::Node& node,
                       const std::string& field) {
  const double v = Seconds(source, node, field);
  if (!(v > 0.0)) Fail(source, node, field, fmt::format("expected a time > 0 s, got {}", v));
  return v;
}

double Metres(const std::string& source, const YAML::Node& node, const std::string& field,
              double min_m) {
  return InRange(source, node, field, min_m, input::kMaxLengthM, "m");
}

double InRange(const std::string& source, const YAML::Node& node, const std::string& field,
               double lo, double hi, std::string_view unit) {
  return input::CheckRange(Number(source, node, field), lo, hi, source, Line(node), field, unit);
}

int Integer(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) Fail(source, node, field, "expected a number");
  return Integer(source, ScalarText{node.Scalar(), Line(node)}, field);
}

int IntegerInRange(const std::string& source, const YAML::Node& node, const std::string& field,
                   int lo, int hi) {
  const int v = Integer(source, node, field);
  if (v < lo) {
    Fail(source, node, field,
         fmt::format("expected at least {} (an integer in [{}, {}]), got {}", lo, lo, hi, v));
  }
  if (v > hi) {
    Fail(source, node, field,
         fmt::format("expected at most {} (an integer in [{}, {}]), got {}", hi, lo, hi, v));
  }
  return v;
}

bool Bool(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) Fail(source, node, field, "expected true or false");
  const std::string& s = node.Scalar();
  if (s == "true" || s == "True" || s == "yes") return true;
  if (s == "false" || s == "False" || s == "no") return false;
  Fail(source, node, field, fmt::format("expected true or false, got {}", input::Quote(s)));
}

std::vector<double> Numbers(const std::string& source, const YAML::Node& node,
                            const std::string& field, std::size_t n) {
  if (!node.IsSequence() || node.size() != n) {
    Fail(source, node, field, fmt::format("expected a list of {} numbers", n));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(Number(source, node[i], fmt::format("{}[{}]", field, i)));
  return out;
}

Pose ReadPose(const std::string& source, const YAML::Node& node, const std::string& field) {
  ExpectMap(source, node, field, {"position", "orientation"});
  const auto p = Numbers(source, Required(source, node, "position", field + ".position"),
                         field + ".position", 3);
  for (std::size_t i = 0; i < 3; ++i) {
    input::CheckRange(p[i], -input::kMaxLengthM, input::kMaxLengthM, source,
                      Line(node["position"][i]), fmt::format("{}.position[{}]", field, i), "m");
  }
  Pose pose;
  pose.position = Eigen::Vector3d(p[0], p[1], p[2]);
  if (node["orientation"]) {
    const auto q = Numbers(source, node["orientation"], field + ".orientation (w, x, y, z)", 4);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (norm < 1e-12)
      Fail(source, node["orientation"], field + ".orientation", "quaternion of norm 0");
    pose.orientation = Eigen::Quaterniond(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
  }
  return pose;
}

namespace {

/// Refuses a key given twice in one map, anywhere in the document. yaml-cpp keeps both pairs
/// and a lookup silently takes the first, so `quantum_s: 2` then `quantum_s: 3` would run with 2.
/// Iterative (no recursion on deep documents); a node reached again through an alias is walked
/// once (yaml-cpp gives an alias the mark of its anchor), so aliases cannot make it blow up.
void CheckDuplicateKeys(const YAML::Node& root, const std::string& source) {
  struct Item {
    YAML::Node node;
    std::string path;
  };
  std::vector<Item> stack{{root, ""}};
  std::set<std::tuple<int, int, int>> seen;  // (position, line, type) of containers walked.
  auto child = [](const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  };
  while (!stack.empty()) {
    Item item = std::move(stack.back());
    stack.pop_back();
    const YAML::Node& n = item.node;
    if (!n.IsMap() && !n.IsSequence()) continue;
    const YAML::Mark m = n.Mark();
    if (!seen.emplace(m.pos, m.line, static_cast<int>(n.Type())).second) continue;
    if (n.IsSequence()) {
      std::size_t i = 0;
      for (const auto& element : n) {
        if (element.IsMap() || element.IsSequence())
          stack.push_back({element, fmt::format("{}[{}]", item.path, i)});
        ++i;
      }
      continue;
    }
    std::map<std::string, int, std::less<>> lines;
    for (const auto& kv : n) {
      if (kv.first.IsScalar()) {
        const std::string& key = kv.first.Scalar();
        const auto [it, inserted] = lines.emplace(key, Line(kv.first));
        if (!inserted) {
          Fail(source, kv.first, child(item.path, key),
               fmt::format("key {} given twice in one map (lines {} and {})", input::Quote(key),
                           it->second, Line(kv.first)));
        }
      }
      if (kv.second.IsMap() || kv.second.IsSequence())
        stack.push_back(
            {kv.second, child(item.path, kv.first.IsScalar() ? kv.first.Scalar() : "?")});
    }
  }
}

}  // namespace

namespace {

/// YAML::Load with its errors as InputError, then the duplicate-key refusal.
YAML::Node LoadChecked(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw InputError(
        source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "(syntax)",
        fmt::format("nested {} levels deep, more than the YAML reader allows", e.depth()));
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "(syntax)", e.msg);
  }
  CheckDuplicateKeys(root, source);
  return root;
}

}  // namespace

YAML::Node LoadText(const std::string& text, const std::string& source) {
  input::CheckText(text, source, input::kYamlLimits);
  return LoadChecked(text, source);
}

YAML::Node LoadFile(const std::string& path) {
  return LoadText(input::ReadTextFile(path, input::kYamlLimits), path);
}

// ---- FlatList --------------------------------------------------------------------------------

const FlatList::Entry* FlatList::Find(const Item& item, std::string_view key) const {
  for (std::size_t e = item.first; e < item.first + item.count; ++e) {
    if (entries[e].key == key) return &entries[e];
  }
  return nullptr;
}

namespace {

/// A character of the plain scalars the direct scan reads: ASCII letters, digits and _ . + -.
/// None of them ends a plain scalar or starts anything else in a flow map.
bool PlainChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '+' || c == '-';
}

/// A plain scalar of PlainChar at `i` (advanced past it); empty when there is none or it is a
/// lone "-" (an indicator, not a scalar).
std::string_view PlainScalar(std::string_view line, std::size_t& i) {
  const std::size_t b = i;
  while (i < line.size() && PlainChar(line[i])) ++i;
  const std::string_view s = line.substr(b, i - b);
  return s == "-" ? std::string_view() : s;
}

/// Plain scalars that YAML reads as null (the scan reads no "~" and no empty value).
bool IsNullText(std::string_view s) { return s == "null" || s == "Null" || s == "NULL"; }

void SkipSpaces(std::string_view line, std::size_t& i) {
  while (i < line.size() && line[i] == ' ') ++i;
}

/// One item line `INDENT- {k: v, k: v}  # comment` (INDENT spaces already checked) into
/// `list`. False for anything else, including a key given twice (left to the full reader
/// for its message).
bool ScanItem(std::string_view line, std::size_t indent, int line_no, FlatList& list) {
  std::size_t i = indent;
  if (i + 3 > line.size() || line[i] != '-' || line[i + 1] != ' ') return false;
  i += 2;
  SkipSpaces(line, i);
  if (i >= line.size() || line[i] != '{') return false;
  ++i;
  SkipSpaces(line, i);
  FlatList::Item item{line_no, true, list.entries.size(), 0};
  if (i < line.size() && line[i] == '}') {
    ++i;
  } else {
    while (true) {
      const std::string_view key = PlainScalar(line, i);
      if (key.empty() || IsNullText(key)) return false;
      SkipSpaces(line, i);
      if (i + 1 >= line.size() || line[i] != ':' || line[i + 1] != ' ') return false;
      ++i;
      SkipSpaces(line, i);
      const std::string_view value = PlainScalar(line, i);
      if (value.empty()) return false;
      constexpr std::size_t kMaxKeys = 16;  // more: the full reader
      if (item.count == kMaxKeys) return false;
      for (std::size_t e = item.first; e < list.entries.size(); ++e) {
        if (list.entries[e].key == key) return false;
      }
      list.entries.push_back({key, line_no,
                              IsNullText(value) ? FlatList::Kind::kNull : FlatList::Kind::kScalar,
                              ScalarText{value, line_no}});
      ++item.count;
      SkipSpaces(line, i);
      if (i < line.size() && line[i] == ',') {
        ++i;
        SkipSpaces(line, i);
        continue;
      }
      if (i < line.size() && line[i] == '}') {
        ++i;
        break;
      }
      return false;
    }
  }
  const std::size_t end = i;
  SkipSpaces(line, i);
  if (i < line.size() && (line[i] != '#' || i == end)) return false;
  list.items.push_back(item);
  return true;
}

/// What the direct scan found: the list, the text without it (its lines left empty, so every
/// other line keeps its number) and the line of `key`.
struct ScannedList {
  FlatList list;
  std::string rest;
  int key_line = 0;
};

/// Scans a top-level `key:` (at column 0, nothing after it but a comment) whose value is a
/// block sequence of one-line flow maps of plain scalars. Nothing (the caller then reads the
/// text with yaml-cpp) for any other form: what the scan accepts is a strict subset of YAML
/// that it reads as yaml-cpp does. Whether `key` is a key of the top-level map is checked by
/// the caller on the rest.
std::optional<ScannedList> ScanFlatList(const std::string& text, std::string_view key) {
  const std::string_view all(text);
  auto line_at = [&](std::size_t pos, std::size_t* next) {
    std::size_t nl = all.find('\n', pos);
    if (nl == std::string_view::npos) nl = all.size();
    *next = nl < all.size() ? nl + 1 : nl;
    std::string_view l = all.substr(pos, nl - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
  };
  // The key's line.
  std::size_t pos = 0, next = 0;
  int line_no = 1;
  while (true) {
    if (pos >= all.size()) return std::nullopt;
    const std::string_view l = line_at(pos, &next);
    if (l.size() > key.size() && l.substr(0, key.size()) == key && l[key.size()] == ':') {
      std::size_t i = key.size() + 1;
      SkipSpaces(l, i);
      if (i < l.size() && (l[i] != '#' || i == key.size() + 1)) return std::nullopt;
      break;
    }
    pos = next;
    ++line_no;
  }
  ScannedList out;
  out.key_line = line_no;
  const std::size_t begin = next;
  pos = next;
  ++line_no;
  std::size_t indent = std::string_view::npos;
  while (pos < all.size()) {
    const std::string_view l = line_at(pos, &next);
    std::size_t i = 0;
    SkipSpaces(l, i);
    if (i < l.size() && l[i] == '\t') return std::nullopt;
    if (i < l.size() && l[i] != '#') {
      if (i == 0 && l[0] != '-') break;  // the next top-level key (or a document marker)
      if (indent == std::string_view::npos) {
        indent = i;
        out.list.line = line_no;
      }
      if (i != indent || !ScanItem(l, i, line_no, out.list)) return std::nullopt;
    }
    pos = next;
    ++line_no;
  }
  if (out.list.items.empty()) return std::nullopt;
  out.list.is_sequence = true;
  // The rest: the list's lines emptied (or dropped, when nothing follows them).
  out.rest.reserve(begin + (all.size() - pos) + static_cast<std::size_t>(line_no));
  out.rest.append(all.substr(0, begin));
  if (pos < all.size()) {
    for (std::size_t k = begin; k < pos; ++k) {
      if (all[k] == '\n') out.rest += '\n';
    }
    out.rest.append(all.substr(pos));
  }
  return out;
}

/// True when the top-level map of `root` is a block map with `key` on `line`, null: the
/// emptied list was its value.
bool IsEmptiedKey(const YAML::Node& root, std::string_view key, int line) {
  if (!root.IsMap() || root.Style() != YAML::EmitterStyle::Block) return false;
  for (const auto& kv : root) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key)
      return Line(kv.first) == line && kv.second.IsNull();
  }
  return false;
}

FlatList::Kind KindOf(const YAML::Node& n) {
  if (n.IsScalar()) return FlatList::Kind::kScalar;
  return n.IsNull() ? FlatList::Kind::kNull : FlatList::Kind::kOther;
}

}  // namespace

FlatList ReadFlatList(const YAML::Node& n) {
  FlatList list;
  list.line = Line(n);
  list.is_sequence = n.IsSequence();
  if (!list.is_sequence) return list;
  list.items.reserve(n.size());
  for (const auto& item : n) {
    FlatList::Item it{Line(item), item.IsMap(), list.entries.size(), 0};
    if (it.is_map) {
      for (const auto& kv : item) {
        list.entries.push_back({kv.first.Scalar(), Line(kv.first), KindOf(kv.second),
                                ScalarText{kv.second.Scalar(), Line(kv.second)}});
        ++it.count;
      }
    }
    list.items.push_back(it);
  }
  return list;
}

ListDocument LoadTextWithList(const std::string& text, const std::string& source,
                              std::string_view key) {
  input::CheckText(text, source, input::kYamlLimits);
  ListDocument doc;
  if (auto scanned = ScanFlatList(text, key)) {
    // The rest is read as usual. Any surprise there (a syntax error, a repeated key, the key
    // not where the scan saw it) and the whole text goes through yaml-cpp, for its message.
    try {
      doc.root = LoadChecked(scanned->rest, source);
      if (IsEmptiedKey(doc.root, key, scanned->key_line)) {
        doc.list = std::move(scanned->list);
        return doc;
      }
    } catch (const InputError&) {
    }
  }
  doc.root = LoadChecked(text, source);
  if (doc.root.IsMap()) {
    const YAML::Node& root = doc.root;
    if (const YAML::Node v = root[std::string(key)]) doc.list = ReadFlatList(v);
  }
  return doc;
}

void ExpectSequence(const std::string& source, const FlatList& list, const Field& field) {
  if (!list.is_sequence) throw InputError(source, list.line, field.str(), "expected a list");
}

void ExpectMap(const std::string& source, const FlatList& list, const FlatList::Item& item,
               const Field& field, std::initializer_list<const char*> allowed) {
  if (!item.is_map) throw InputError(source, item.line, field.str(), "expected a map");
  for (std::size_t e = item.first; e < item.first + item.count; ++e)
    CheckKey(source, list.entries[e].key, list.entries[e].key_line, field, allowed);
}

const FlatList::Entry& Required(const std::string& source, const FlatList& list,
                                const FlatList::Item& item, const char* key, const Field& field) {
  const FlatList::Entry* e = list.Find(item, key);
  if (e == nullptr || e->kind == FlatList::Kind::kNull)
    throw InputError(source, item.line, field.str(), "missing required field");
  return *e;
}

std::string_view String(const std::string& source, const FlatList::Entry& entry,
                        const Field& field) {
  if (entry.kind != FlatList::Kind::kScalar)
    throw InputError(source, entry.value.line, field.str(), "expected a string");
  return entry.value.text;
}

double Seconds(const std::string& source, const FlatList::Entry& entry, const Field& field,
               double min_s) {
  if (entry.kind != FlatList::Kind::kScalar)
    throw InputError(source, entry.value.line, field.str(), "expected a number");
  return Seconds(source, entry.value, field, min_s);
}

int Integer(const std::string& source, const FlatList::Entry& entry, const Field& field) {
  if (entry.kind != FlatList::Kind::kScalar)
    throw InputError(source, entry.value.line, field.str(), "expected a number");
  return Integer(source, entry.value, field);
}

}  // namespace robosched::yaml
