#include "robosched/behaviors/yaml_fields.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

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
      Fail(source, node, field, fmt::format("expected a finite number, got '{}'", s));
    }
    Fail(source, node, field, fmt::format("expected a number, got '{}'", s));
  }
  if (!std::isfinite(v))
    Fail(source, node, field, fmt::format("expected a finite number, got '{}'", s));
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

int Integer(const std::string& source, const YAML::Node& node, const std::string& field) {
  const double v = Number(source, node, field);
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    Fail(source, node, field, fmt::format("expected an integer, got {}", node.Scalar()));
  }
  return static_cast<int>(v);
}

bool Bool(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) Fail(source, node, field, "expected true or false");
  const std::string& s = node.Scalar();
  if (s == "true" || s == "True" || s == "yes") return true;
  if (s == "false" || s == "False" || s == "no") return false;
  Fail(source, node, field, fmt::format("expected true or false, got '{}'", s));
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

YAML::Node LoadText(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "(syntax)", e.msg);
  }
}

YAML::Node LoadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "(file)", "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return LoadText(ss.str(), path);
}

}  // namespace robosched::yaml
