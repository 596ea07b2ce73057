#include "robosched/behaviors/object_io.hpp"

#include <fmt/format.h>

#include <set>
#include <sstream>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/yaml_fields.hpp"

namespace robosched {

Resource ParseObject(const YAML::Node& n, const std::string& src, const std::string& field,
                     const std::vector<std::string>& extra_keys) {
  if (!n.IsMap()) yaml::Fail(src, n, field, "expected a map");
  static const std::vector<std::string> kKeys = {"id", "type", "size", "pose", "features"};
  for (const auto& kv : n) {
    const std::string key = kv.first.Scalar();
    bool ok = std::find(kKeys.begin(), kKeys.end(), key) != kKeys.end() ||
              std::find(extra_keys.begin(), extra_keys.end(), key) != extra_keys.end();
    if (!ok) {
      std::vector<std::string> all = kKeys;
      all.insert(all.end(), extra_keys.begin(), extra_keys.end());
      yaml::Fail(src, kv.first, field + "." + key,
                 fmt::format("unknown field; expected one of: {}", fmt::join(all, ", ")));
    }
  }
  Resource r;
  r.kind = ResourceKind::kSceneObject;
  r.preemptive = false;
  r.id = yaml::String(src, yaml::Required(src, n, "id", field + ".id"), field + ".id");
  r.type = yaml::String(src, yaml::Required(src, n, "type", field + ".type"), field + ".type");
  if (n["size"]) {
    const auto s = yaml::Numbers(src, n["size"], field + ".size", 3);
    for (std::size_t i = 0; i < 3; ++i) {
      if (s[i] < 0.0) yaml::Fail(src, n["size"], field + ".size", "sizes must be >= 0 (metres)");
      yaml::Metres(src, n["size"][i], fmt::format("{}.size[{}]", field, i), 0.0);
    }
    r.size_m = Eigen::Vector3d(s[0], s[1], s[2]);
  }
  r.pose = yaml::ReadPose(src, yaml::Required(src, n, "pose", field + ".pose"), field + ".pose");
  if (n["features"]) {
    if (!n["features"].IsMap())
      yaml::Fail(src, n["features"], field + ".features", "expected a map");
    for (const auto& kv : n["features"]) {
      if (!kv.second.IsScalar()) {
        yaml::Fail(src, kv.second, field + ".features." + kv.first.Scalar(),
                   "expected a scalar value");
      }
      const std::string& s = kv.second.Scalar();
      std::istringstream in(s);
      in.imbue(std::locale::classic());
      double v = 0.0;
      in >> v;
      if (!in.fail() && in.eof() && std::isfinite(v)) {
        r.features[kv.first.Scalar()] = v;
      } else {
        r.features[kv.first.Scalar()] = s;
      }
    }
  }
  return r;
}

std::vector<Resource> ParseObjects(const YAML::Node& n, const std::string& src,
                                   const std::string& field) {
  yaml::ExpectSequence(src, n, field);
  std::vector<Resource> out;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string f = fmt::format("{}[{}]", field, i);
    out.push_back(ParseObject(n[i], src, f));
    if (!ids.insert(out.back().id).second) {
      yaml::Fail(src, n[i]["id"], f + ".id",
                 fmt::format("object id {} used twice", input::Quote(out.back().id)));
    }
  }
  return out;
}

}  // namespace robosched
