#include "robosched/behaviors/learning/demonstration_io.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/object_io.hpp"
#include "robosched/behaviors/yaml_fields.hpp"
#include "robosched/common/csv_writer.hpp"

namespace robosched::learning {
namespace {

constexpr std::array<const char*, 9> kColumns = {"t",  "x",  "y",  "z",      "qw",
                                                 "qx", "qy", "qz", "gripper"};
constexpr std::string_view kHeader = "t,x,y,z,qw,qx,qy,qz,gripper";

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

double ParseCell(std::string_view cell, const std::string& source, int line, const char* column) {
  cell = Trim(cell);
  if (cell.empty()) throw InputError(source, line, column, "empty value");
  if (cell.front() == '+') cell.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec != std::errc() || ptr != cell.data() + cell.size()) {
    throw InputError(source, line, column,
                     fmt::format("expected a number, got {}", input::Quote(cell)));
  }
  if (!std::isfinite(v))
    throw InputError(source, line, column, "NaN and infinities are not allowed");
  return v;
}

}  // namespace

const SceneObject* Scene::Find(const std::string& id) const {
  for (const auto& o : objects) {
    if (o.resource.id == id) return &o;
  }
  return nullptr;
}

double DefaultHullRadius(const Eigen::Vector3d& size_m) {
  return 0.5 * size_m.norm() + kDefaultHullMarginM;
}

Trajectory ParseTrajectoryCsv(const std::string& text, const std::string& source) {
  input::CheckText(text, source, input::kTrajectoryCsvLimits);
  Trajectory traj;
  std::size_t pos = 0;
  int line = 0;
  bool header_seen = false;
  std::size_t renormalised = 0;
  int first_renormalised_line = 0;
  double worst_norm_error = 0.0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view raw(text.data() + pos, end - pos);
    pos = end + 1;
    ++line;
    const std::string_view row = Trim(raw);
    if (!header_seen) {
      if (row != kHeader) {
        throw InputError(source, line, "header",
                         fmt::format("expected exactly '{}', got {}", kHeader, input::Quote(row)));
      }
      header_seen = true;
      continue;
    }
    if (row.empty()) continue;  // tolerate blank lines (e.g. a trailing newline)
    std::array<double, 9> v{};
    std::size_t start = 0;
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      const std::size_t comma = row.find(',', start);
      const bool last = c + 1 == kColumns.size();
      if (!last && comma == std::string_view::npos) {
        throw InputError(source, line, kColumns[c],
                         fmt::format("expected 9 comma-separated values, found {}", c + 1));
      }
      if (last && comma != std::string_view::npos) {
        throw InputError(source, line, "row", "expected 9 comma-separated values, found more");
      }
      const std::string_view cell =
          row.substr(start, last ? std::string_view::npos : comma - start);
      v[c] = ParseCell(cell, source, line, kColumns[c]);
      start = comma + 1;
    }
    input::CheckSeconds(v[0], source, line, "t", -input::kMaxInputSeconds);
    for (std::size_t c = 1; c <= 3; ++c) {
      input::CheckRange(v[c], -input::kMaxLengthM, input::kMaxLengthM, source, line, kColumns[c],
                        "m");
    }
    const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (norm < 1e-9) throw InputError(source, line, "qw,qx,qy,qz", "quaternion of norm 0");
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      if (renormalised == 0) first_renormalised_line = line;
      ++renormalised;
      worst_norm_error = std::max(worst_norm_error, std::abs(norm - 1.0));
    }
    if (v[8] < 0.0 || v[8] > 1.0) {
      throw InputError(source, line, "gripper", "expected a value in [0, 1] (0 open, 1 closed)");
    }
    if (!traj.samples.empty() && !(v[0] > traj.samples.back().t_s)) {
      throw InputError(source, line, "t",
                       fmt::format("time must increase strictly ({} s after {} s)", v[0],
                                   traj.samples.back().t_s));
    }
    TrajectorySample s;
    s.t_s = v[0];
    s.pose.position = Eigen::Vector3d(v[1], v[2], v[3]);
    s.pose.orientation = Eigen::Quaterniond(v[4] / norm, v[5] / norm, v[6] / norm, v[7] / norm);
    s.gripper = v[8];
    traj.samples.push_back(s);
  }
  if (!header_seen)
    throw InputError(source, 1, "header", fmt::format("empty file; expected '{}'", kHeader));
  if (traj.samples.size() < 2) {
    throw InputError(source, line, "samples",
                     fmt::format("expected at least two samples, found {}", traj.samples.size()));
  }
  if (renormalised > 0) {
    std::cerr << fmt::format(
        "warning: {}:{}: {} quaternion(s) were not unit length (worst |norm - 1| = {:.3g}); "
        "normalised\n",
        source, first_renormalised_line, renormalised, worst_norm_error);
  }
  return traj;
}

Trajectory LoadTrajectoryCsv(const std::string& path) {
  return ParseTrajectoryCsv(input::ReadTextFile(path, input::kTrajectoryCsvLimits), path);
}

std::string FormatTrajectoryCsv(const Trajectory& trajectory) {
  CsvWriter csv;
  csv.Row(SplitCsvRecord(kHeader));
  for (const auto& s : trajectory.samples) {
    const auto& p = s.pose.position;
    const auto& q = s.pose.orientation;
    csv.Field(s.t_s).Field(p.x()).Field(p.y()).Field(p.z());
    csv.Field(q.w()).Field(q.x()).Field(q.y()).Field(q.z()).Field(s.gripper).EndRow();
  }
  return csv.Take();
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path));
  out << text;
  if (!out) throw std::runtime_error(fmt::format("error while writing '{}'", path));
}

void SaveTrajectoryCsv(const Trajectory& trajectory, const std::string& path) {
  WriteTextFile(path, FormatTrajectoryCsv(trajectory));
}

Scene ParseScene(const std::string& yaml_text, const std::string& src) {
  const YAML::Node root = yaml::LoadText(yaml_text, src);
  yaml::ExpectMap(src, root, "", {"tcp_start", "tcp_hull_radius_m", "objects"});
  Scene scene;
  scene.tcp_start =
      yaml::ReadPose(src, yaml::Required(src, root, "tcp_start", "tcp_start"), "tcp_start");
  if (root["tcp_hull_radius_m"]) {
    scene.tcp_hull_radius_m = yaml::Positive(src, root["tcp_hull_radius_m"], "tcp_hull_radius_m");
    yaml::Metres(src, root["tcp_hull_radius_m"], "tcp_hull_radius_m", 0.0);
  }
  const YAML::Node objects = yaml::Required(src, root, "objects", "objects");
  yaml::ExpectSequence(src, objects, "objects");
  if (objects.size() == 0) yaml::Fail(src, objects, "objects", "a scene needs at least one object");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string f = fmt::format("objects[{}]", i);
    SceneObject o;
    o.resource = ParseObject(objects[i], src, f, {"hull_radius_m"});
    if (o.resource.id == "arm" || o.resource.id == "gripper") {
      yaml::Fail(
          src, objects[i]["id"], f + ".id",
          fmt::format("{} is reserved for the robot's resources", input::Quote(o.resource.id)));
    }
    if (!ids.insert(o.resource.id).second) {
      yaml::Fail(src, objects[i]["id"], f + ".id",
                 fmt::format("object id {} used twice", input::Quote(o.resource.id)));
    }
    if (objects[i]["hull_radius_m"]) {
      o.hull_radius_m = yaml::Positive(src, objects[i]["hull_radius_m"], f + ".hull_radius_m");
      yaml::Metres(src, objects[i]["hull_radius_m"], f + ".hull_radius_m", 0.0);
    } else {
      o.hull_radius_m = DefaultHullRadius(o.resource.size_m);
    }
    scene.objects.push_back(std::move(o));
  }
  return scene;
}

Scene LoadScene(const std::string& path) {
  return ParseScene(input::ReadTextFile(path, input::kYamlLimits), path);
}

namespace {
std::string FormatPose(const Pose& p) {
  const auto& q = p.orientation;
  return fmt::format("{{position: [{}, {}, {}], orientation: [{}, {}, {}, {}]}}", p.position.x(),
                     p.position.y(), p.position.z(), q.w(), q.x(), q.y(), q.z());
}
}  // namespace

std::string FormatScene(const Scene& scene) {
  std::string out;
  out += fmt::format("tcp_start: {}\n", FormatPose(scene.tcp_start));
  out += fmt::format("tcp_hull_radius_m: {}\n", scene.tcp_hull_radius_m);
  out += "objects:\n";
  for (const auto& o : scene.objects) {
    const Resource& r = o.resource;
    out += fmt::format("  - id: {}\n    type: {}\n", r.id, r.type);
    out += fmt::format("    size: [{}, {}, {}]\n", r.size_m.x(), r.size_m.y(), r.size_m.z());
    out += fmt::format("    pose: {}\n", FormatPose(r.pose));
    if (!r.features.empty()) {
      std::vector<std::string> fs;
      for (const auto& [k, v] : r.features) fs.push_back(fmt::format("{}: {}", k, ToString(v)));
      out += fmt::format("    features: {{{}}}\n", fmt::join(fs, ", "));
    }
    out += fmt::format("    hull_radius_m: {}\n", o.hull_radius_m);
  }
  return out;
}

Scene ShiftObject(Scene scene, const std::string& id, const Eigen::Vector3d& d, double dyaw_rad) {
  for (auto& o : scene.objects) {
    if (o.resource.id == id) {
      o.resource.pose.position += d;
      o.resource.pose.orientation =
          (YawRotation(dyaw_rad) * o.resource.pose.orientation).normalized();
      return scene;
    }
  }
  throw std::invalid_argument(fmt::format("no object '{}' in the scene", id));
}

Scene TransformScene(Scene scene, const Eigen::Vector3d& d, double yaw_rad) {
  const Eigen::Quaterniond rz = YawRotation(yaw_rad);
  auto apply = [&](Pose& p) {
    p.position = rz * p.position + d;
    p.orientation = (rz * p.orientation).normalized();
  };
  apply(scene.tcp_start);
  for (auto& o : scene.objects) apply(o.resource.pose);
  return scene;
}

}  // namespace robosched::learning
