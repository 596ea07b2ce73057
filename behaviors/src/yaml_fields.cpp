#include "robosched/behaviors/yaml_fields.hpp"

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>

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

void ExpectMap(const std::string& source, const YAML::Node& node, const std::string& field,
               std::initializer_list<const char*> allowed) {
  if (!node.IsMap()) Fail(source, node, field, "expected a map");
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::vector<std::string> names(allowed.begin(), allowed.end());
      Fail(source, kv.first, field.empty() ? key : field + "." + key,
           fmt::format("unknown field; expected one of: {}", fmt::join(names, ", ")));
    }
  }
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

double Number(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) Fail(source, node, field, "expected a number");
  const std::string& s = node.Scalar();
  double v = 0.0;
  std::istringstream in(s);
  in.imbue(std::locale::classic());
  in >> v;
  if (in.fail() || !in.eof()) {
    const std::string lower = [&] {
      std::string l = s;
      for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return l;
    }();
    if (lower == ".nan" || lower == "nan" || lower == ".inf" || lower == "-.inf" ||
        lower == "inf") {
      Fail(source, node, field, fmt::format("expected a finite number, got {}", input::Quote(s)));
    }
    Fail(source, node, field, fmt::format("expected a number, got {}", input::Quote(s)));
  }
  if (!std::isfinite(v))
    Fail(source, node, field, fmt::format("expected a finite number, got {}", input::Quote(s)));
  return v;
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
  return input::CheckSeconds(Number(source, node, field), source, Line(node), field, min_s);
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
  const double v = Number(source, node, field);
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    Fail(source, node, field,
         fmt::format("expected an integer in [-1e9, 1e9], got {}", input::Quote(node.Scalar())));
  }
  return static_cast<int>(v);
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

YAML::Node LoadText(const std::string& text, const std::string& source) {
  input::CheckText(text, source, input::kYamlLimits);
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

YAML::Node LoadFile(const std::string& path) {
  return LoadText(input::ReadTextFile(path, input::kYamlLimits), path);
}

}  // namespace robosched::yaml
