#include "robosched/sim/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string_view>
#include <unordered_set>

#include "robosched/behaviors/behavior_io.hpp"
#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/behaviors/object_io.hpp"
#include "robosched/behaviors/yaml_fields.hpp"
#include "robosched/scheduler/policy.hpp"

namespace robosched {

Pose DeployArea::SlotPose(int i) const {
  Pose p = pose;
  p.position = pose.Apply(Eigen::Vector3d(pitch_m * i, 0.0, 0.0));
  return p;
}

namespace {

/// Bounds on counts where a larger number is surely a mistake (and would make the simulator
/// loop over it): deploy slots per area, objects per slot, placement retries.
constexpr int kMaxDeploySlots = 10000;
constexpr int kMaxStack = 1000;
constexpr int kMaxRetries = 1000;
/// Physical ranges of --physics properties.
constexpr double kMaxMassKg = 1e5;
constexpr double kMaxFriction = 100.0;

/// A job's behavior: one abstract action of `burst_s` that needs the job's token and the arm.
std::shared_ptr<const Behavior> JobBehavior(const std::string& id, double burst_s) {
  BehaviorBuilder b(id);
  const std::size_t s0 = b.AddState("waiting");
  const std::size_t s1 = b.AddState("done", true);
  b.SetInitial(s0);
  Transition t;
  t.from = s0;
  t.to = s1;
  t.conditions.resize(2);
  Condition& token = t.conditions[0];
  token.ref = "job";
  token.type = "job";
  token.features.push_back({"id", FeatureRequirement::Op::kEquals, id, 0, 0, {}});
  token.applied.push_back({id, 0, 0});
  Condition& arm = t.conditions[1];
  arm.ref = "arm";
  arm.type = "arm";
  t.action.fixed_duration_s = burst_s;
  b.AddTransition(std::move(t));
  return std::make_shared<const Behavior>(std::move(b).Build());
}

void ReadJobs(const std::string& src, const yaml::FlatList& jobs, Scenario& s) {
  yaml::ExpectSequence(src, jobs, "jobs");
  std::unordered_set<std::string_view> ids;
  ids.reserve(jobs.items.size());
  s.behaviors.reserve(s.behaviors.size() + jobs.items.size());
  s.objects.reserve(s.objects.size() + jobs.items.size());
  for (std::size_t i = 0; i < jobs.items.size(); ++i) {
    const yaml::FlatList::Item& j = jobs.items[i];
    yaml::ExpectMap(src, jobs, j, yaml::Field("jobs", i),
                    {"id", "arrival_s", "burst_s", "priority"});
    const yaml::Field id_field("jobs", i, "id");
    const yaml::FlatList::Entry& id_entry = yaml::Required(src, jobs, j, "id", id_field);
    const std::string_view id_text = yaml::String(src, id_entry, id_field);
    if (!ids.insert(id_text).second) {
      throw InputError(src, id_entry.value.line, id_field.str(),
                       fmt::format("job id {} used twice", input::Quote(id_text)));
    }
    const std::string id(id_text);
    const yaml::FlatList::Entry* arrival_entry = jobs.Find(j, "arrival_s");
    const double arrival =
        arrival_entry ? yaml::Seconds(src, *arrival_entry, yaml::Field("jobs", i, "arrival_s"))
                      : 0.0;
    const yaml::Field burst_field("jobs", i, "burst_s");
    const double burst =
        yaml::Seconds(src, yaml::Required(src, jobs, j, "burst_s", burst_field), burst_field);
    const yaml::FlatList::Entry* priority_entry = jobs.Find(j, "priority");
    const int priority =
        priority_entry ? yaml::Integer(src, *priority_entry, yaml::Field("jobs", i, "priority"))
                       : 0;
    ScenarioBehavior& sb = s.behaviors.emplace_back();
    sb.behavior = JobBehavior(id, burst);
    sb.priority = priority;
    sb.source = src;
    ScenarioObject& obj = s.objects.emplace_back();
    obj.resource.id = id;
    obj.resource.type = "job";
    obj.resource.features.emplace("id", id);
    obj.arrival_s = arrival;
  }
}

WorkcellBox ReadBox(const std::string& src, const YAML::Node& n, const std::string& f,
                    std::initializer_list<const char*> extra) {
  if (extra.size() > 0) {
    yaml::ExpectMap(src, n, f, {"id", "size", "pose"});
  } else {
    yaml::ExpectMap(src, n, f, {"size", "pose"});
  }
  WorkcellBox b;
  const auto size = yaml::Numbers(src, yaml::Required(src, n, "size", f + ".size"), f + ".size", 3);
  for (std::size_t i = 0; i < size.size(); ++i) {
    if (!(size[i] > 0.0)) yaml::Fail(src, n["size"], f + ".size", "box sizes must be > 0 (metres)");
    yaml::Metres(src, n["size"][i], fmt::format("{}.size[{}]", f, i), 0.0);
  }
  b.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
  b.pose = yaml::ReadPose(src, yaml::Required(src, n, "pose", f + ".pose"), f + ".pose");
  return b;
}

}  // namespace

namespace {

/// `on_unstable_placement` and `max_retries` of a scenario's behavior entry (they override the
/// behavior file's, e.g. for behaviors learned from a demonstration).
PlacementPolicy ReadPlacementPolicy(const std::string& src, const YAML::Node& n,
                                    const std::string& f) {
  PlacementPolicy policy;
  if (const YAML::Node v = n["on_unstable_placement"]) {
    const std::string name = yaml::String(src, v, f + ".on_unstable_placement");
    if (name == "fail") {
      policy.on_unstable = UnstablePlacementPolicy::kFail;
    } else if (name == "retry") {
      policy.on_unstable = UnstablePlacementPolicy::kRetry;
      policy.max_retries = 1;
    } else if (name == "continue") {
      policy.on_unstable = UnstablePlacementPolicy::kContinue;
    } else {
      yaml::Fail(src, v, f + ".on_unstable_placement",
                 fmt::format("expected fail, retry or continue, got {}", input::Quote(name)));
    }
  }
  if (const YAML::Node v = n["max_retries"]) {
    if (policy.on_unstable != UnstablePlacementPolicy::kRetry)
      yaml::Fail(src, v, f + ".max_retries", "only allowed with on_unstable_placement: retry");
    policy.max_retries = yaml::IntegerInRange(src, v, f + ".max_retries", 1, kMaxRetries);
  }
  return policy;
}

/// A file named relative to the scenario's folder, which must exist: its normalised path.
std::string ExistingFile(const std::string& src, const YAML::Node& n, const std::string& f,
                         const std::string& base_dir) {
  const std::filesystem::path path = std::filesystem::path(base_dir) / yaml::String(src, n, f);
  if (!std::filesystem::is_regular_file(path)) {
    yaml::Fail(src, n, f,
               fmt::format("robot description {} not found", input::Quote(path.string())));
  }
  return path.lexically_normal().string();
}

/// robot.allowed_collisions: [[link_a, link_b], ...]; the names are checked against the robot
/// when it is loaded.
void ReadAllowedCollisions(const std::string& src, const YAML::Node& n, Workcell& w) {
  yaml::ExpectSequence(src, n, "robot.allowed_collisions");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string f = fmt::format("robot.allowed_collisions[{}]", i);
    yaml::ExpectSequence(src, n[i], f);
    if (n[i].size() != 2) yaml::Fail(src, n[i], f, "expected a pair [link_a, link_b]");
    const std::string a = yaml::String(src, n[i][0], f + "[0]");
    const std::string b = yaml::String(src, n[i][1], f + "[1]");
    if (a == b) yaml::Fail(src, n[i], f, fmt::format("names link {} twice", input::Quote(a)));
    w.allowed_collisions.emplace_back(a, b);
  }
}

/// An acceleration limit in [kMinAccel, kMaxAccel], or 0 (unlimited) when `zero_unlimited`.
double Acceleration(const std::string& src, const YAML::Node& n, const std::string& field,
                    std::string_view unit, bool zero_unlimited = true) {
  constexpr double kMinAccel = 1e-3, kMaxAccel = 1e5;
  const double a = yaml::InRange(src, n, field, 0.0, kMaxAccel, unit);
  if (a < kMinAccel && (a > 0.0 || !zero_unlimited)) {
    throw InputError(src, n.Mark().line + 1, field,
                     fmt::format("expected {}at least {} {}, got {}",
                                 zero_unlimited ? "0 (unlimited) or " : "", kMinAccel, unit, a));
  }
  return a;
}

/// robot.linear_accel_m_per_s2, angular_accel_rad_per_s2, switch_overhead_s and
/// joint_accel_rad_per_s2 (one number, or a list of one per joint).
void ReadRobotTiming(const std::string& src, const YAML::Node& r, RobotLimits& l) {
  if (r["linear_accel_m_per_s2"]) {
    l.linear_accel_m_per_s2 =
        Acceleration(src, r["linear_accel_m_per_s2"], "robot.linear_accel_m_per_s2", "m/s^2");
  }
  if (r["angular_accel_rad_per_s2"]) {
    l.angular_accel_rad_per_s2 = Acceleration(src, r["angular_accel_rad_per_s2"],
                                              "robot.angular_accel_rad_per_s2", "rad/s^2");
  }
  if (r["switch_overhead_s"]) {
    l.switch_overhead_s = yaml::Seconds(src, r["switch_overhead_s"], "robot.switch_overhead_s");
  }
  if (const YAML::Node j = r["joint_accel_rad_per_s2"]) {
    const std::string field = "robot.joint_accel_rad_per_s2";
    l.joint_accel_rad_per_s2.clear();
    if (j.IsScalar()) {
      l.joint_accel_rad_per_s2.push_back(Acceleration(src, j, field, "rad/s^2", false));
      return;
    }
    yaml::ExpectSequence(src, j, field);
    for (std::size_t i = 0; i < j.size(); ++i) {
      l.joint_accel_rad_per_s2.push_back(
          Acceleration(src, j[i], fmt::format("{}[{}]", field, i), "rad/s^2", false));
    }
  }
}

/// robot.tcp: {link: NAME, offset: {position: [x, y, z], orientation: [w, x, y, z]}}.
void ReadTcp(const std::string& src, const YAML::Node& n, Workcell& w) {
  yaml::ExpectMap(src, n, "robot.tcp", {"link", "offset"});
  w.tcp_link =
      yaml::String(src, yaml::Required(src, n, "link", "robot.tcp.link"), "robot.tcp.link");
  if (n["offset"]) w.tcp_offset = yaml::ReadPose(src, n["offset"], "robot.tcp.offset");
}

/// robot.tool_geometry: [{box: [sx, sy, sz], pose}, {cylinder: {radius, length}, pose}, ...].
void ReadToolGeometry(const std::string& src, const YAML::Node& n, Workcell& w) {
  yaml::ExpectSequence(src, n, "robot.tool_geometry");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string f = fmt::format("robot.tool_geometry[{}]", i);
    yaml::ExpectMap(src, n[i], f, {"box", "cylinder", "pose"});
    ToolShape shape;
    if (n[i]["box"].IsDefined() == n[i]["cylinder"].IsDefined()) {
      yaml::Fail(src, n[i], f,
                 "expected exactly one of box: [sx, sy, sz] or cylinder: {radius, length}");
    }
    if (n[i]["box"]) {
      const auto size = yaml::Numbers(src, n[i]["box"], f + ".box", 3);
      for (std::size_t k = 0; k < 3; ++k) {
        if (!(size[k] > 0.0))
          yaml::Fail(src, n[i]["box"], f + ".box", "box sizes must be > 0 (metres)");
        yaml::Metres(src, n[i]["box"][k], fmt::format("{}.box[{}]", f, k), 0.0);
      }
      shape.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
    } else {
      const YAML::Node c = n[i]["cylinder"];
      yaml::ExpectMap(src, c, f + ".cylinder", {"radius", "length"});
      shape.kind = ToolShape::Kind::kCylinder;
      for (const char* key : {"radius", "length"}) {
        const std::string field = f + ".cylinder." + key;
        const YAML::Node v = yaml::Required(src, c, key, field);
        const double m = yaml::Metres(src, v, field, 0.0);
        if (!(m > 0.0)) yaml::Fail(src, v, field, "must be > 0 (metres)");
        (std::string_view(key) == "radius" ? shape.radius_m : shape.length_m) = m;
      }
    }
    if (n[i]["pose"]) shape.pose = yaml::ReadPose(src, n[i]["pose"], f + ".pose");
    w.tool_geometry.push_back(shape);
  }
}

/// A copy of `b` with another placement policy.
Behavior WithPlacementPolicy(const Behavior& b, PlacementPolicy policy) {
  BehaviorBuilder builder(b.name());
  for (std::size_t i = 0; i < b.states().size(); ++i) builder.AddState(b.states()[i], b.IsFinal(i));
  builder.SetInitial(b.initial_state());
  for (const auto& t : b.transitions()) builder.AddTransition(t);
  builder.SetPlacementPolicy(policy);
  return std::move(builder).Build();
}

/// Reads the top-level option `key`, if given, by the names `named` knows; an unknown name is
/// refused with `expected` and the name.
template <typename T>
void ReadNamed(const std::string& src, const YAML::Node& root, const char* key,
               std::optional<T> (*named)(std::string_view), const char* expected, T& out) {
  const YAML::Node n = root[key];
  if (!n) return;
  const std::string v = yaml::String(src, n, key);
  const std::optional<T> value = named(v);
  if (!value) yaml::Fail(src, n, key, std::string(expected) + input::Quote(v));
  out = *value;
}

}  // namespace

std::optional<PreemptAt> PreemptAtNamed(std::string_view name) {
  for (const PreemptAt v : {PreemptAt::kInstant, PreemptAt::kSegmentEnd, PreemptAt::kGripperEmpty})
    if (name == ToString(v)) return v;
  return std::nullopt;
}

std::optional<RrNewProcess> RrNewProcessNamed(std::string_view name) {
  for (const RrNewProcess v : {RrNewProcess::kTail, RrNewProcess::kHead})
    if (name == ToString(v)) return v;
  return std::nullopt;
}

const char* ToString(PreemptAt v) {
  switch (v) {
    case PreemptAt::kSegmentEnd:
      return "segment_end";
    case PreemptAt::kGripperEmpty:
      return "gripper_empty";
    case PreemptAt::kInstant:
      break;
  }
  return "instant";
}

const char* ToString(RrNewProcess v) { return v == RrNewProcess::kHead ? "head" : "tail"; }

std::optional<ConnectFrom> ConnectFromNamed(std::string_view name) {
  for (const ConnectFrom v : {ConnectFrom::kHome, ConnectFrom::kCurrent})
    if (name == ToString(v)) return v;
  return std::nullopt;
}

std::optional<DeployPolicy> DeployPolicyNamed(std::string_view name) {
  for (const DeployPolicy v : {DeployPolicy::kFixedRow, DeployPolicy::kNearestFree})
    if (name == ToString(v)) return v;
  return std::nullopt;
}

const char* ToString(ConnectFrom v) { return v == ConnectFrom::kCurrent ? "current" : "home"; }

const char* ToString(DeployPolicy v) {
  return v == DeployPolicy::kNearestFree ? "nearest_free" : "fixed_row";
}

namespace {

// ---- extends: a scenario file written as changes to another ----------------------------------

/// Files an `extends:` chain may hold (the file itself and the ones it extends, transitively).
constexpr std::size_t kMaxExtendsDepth = 16;

/// One file of a scenario document: where its lines are in the merged document (each file's lines
/// are shifted past the ones before it, so that a node's line tells its file) and the folder its
/// relative paths resolve from.
struct SourceFile {
  std::string path, dir;
  int first_line = 0;  ///< Lines first_line + 1 .. first_line + lines are this file's.
  int lines = 0;
};

/// The files of a document, the extending one first.
class SourceFiles {
 public:
  void Add(SourceFile f) { files_.push_back(std::move(f)); }
  bool empty() const { return files_.empty(); }
  /// The file whose lines hold `line` (the first file for a line outside every file).
  const SourceFile& At(int line) const {
    for (const SourceFile& f : files_)
      if (line > f.first_line && line <= f.first_line + f.lines) return f;
    return files_.front();
  }
  /// The folder a path written at `node` resolves from.
  const std::string& DirOf(const YAML::Node& node) const { return At(yaml::Line(node)).dir; }
  /// `e` thrown while reading the merged document of `src`, naming the file and line it is in.
  InputError Locate(const InputError& e, const std::string& src) const {
    if (e.file() != src || files_.size() < 2) return e;
    const SourceFile& f = At(e.line());
    if (f.first_line == 0) return e;
    // The message is "FILE:LINE: field 'F': WHAT": keep WHAT.
    const std::string prefix = InputError(e.file(), e.line(), e.field(), "").what();
    const std::string what = std::string(e.what()).substr(prefix.size());
    return InputError(f.path, e.line() - f.first_line, e.field(), what);
  }

 private:
  std::vector<SourceFile> files_;
};

int LineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
}

/// Merges `over` into `base` key by key: maps merge recursively, anything else in `over`
/// (scalars, lists, null) replaces what `base` has. The nodes keep their marks (lines).
void MergeOver(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string key = kv.first.Scalar();
    const YAML::Node& lookup = base;  // const: looking a key up does not add it
    YAML::Node mine = lookup[key];
    if (!mine.IsDefined()) {
      base.force_insert(kv.first, kv.second);
    } else if (mine.IsMap() && kv.second.IsMap()) {
      MergeOver(mine, kv.second);
    } else {
      mine = kv.second;
    }
  }
}

/// The document of file `src` (text `text`, folder `dir`) with the files it extends merged under
/// it. Its lines start after `first_line` lines; `chain` holds the files being extended (their
/// canonical paths), for cycles and depth.
YAML::Node LoadExtending(const std::string& text, const std::string& src, const std::string& dir,
                         int first_line, std::vector<std::string>& chain, SourceFiles& files) {
  // Read as it is first, so that its own errors name its own lines.
  const YAML::Node plain = yaml::LoadText(text, src);
  const int lines = LineCount(text);
  files.Add({src, dir, first_line, lines});
  YAML::Node root =
      first_line == 0 ? plain : yaml::LoadText(std::string(first_line, '\n') + text, src);
  const YAML::Node ext = plain.IsMap() ? plain["extends"] : YAML::Node();
  if (!ext) return root;
  const std::string name = yaml::String(src, ext, "extends");
  const std::filesystem::path path = std::filesystem::path(dir) / name;
  if (!std::filesystem::is_regular_file(path))
    yaml::Fail(src, ext, "extends",
               fmt::format("scenario file {} not found", input::Quote(path.string())));
  const std::string canonical = std::filesystem::weakly_canonical(path).string();
  if (std::find(chain.begin(), chain.end(), canonical) != chain.end())
    yaml::Fail(src, ext, "extends",
               fmt::format("{} extends itself (a cycle of extends:)", input::Quote(path.string())));
  if (chain.size() >= kMaxExtendsDepth)
    yaml::Fail(src, ext, "extends",
               fmt::format("more than {} files in a chain of extends:", kMaxExtendsDepth));
  chain.push_back(canonical);
  const std::string base_src = path.lexically_normal().string();
  YAML::Node base = LoadExtending(input::ReadTextFile(base_src, input::kYamlLimits), base_src,
                                  path.parent_path().lexically_normal().string(),
                                  first_line + lines, chain, files);
  if (!base.IsMap()) throw InputError(base_src, 1, "", "expected a map (a scenario to extend)");
  root.remove("extends");
  MergeOver(base, root);
  return base;
}

Scenario ParseDocument(const yaml::ListDocument& doc, const std::string& src,
                       const SourceFiles& files);

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& src,
                       const std::string& base_dir) {
  // The jobs list is read without a node per value (100,000 jobs in a fraction of a second).
  yaml::ListDocument doc = yaml::LoadTextWithList(text, src, "jobs");
  SourceFiles files;
  if (doc.root.IsMap() && doc.root["extends"]) {
    // A file written as changes to another: the merged document, jobs read from its nodes.
    std::vector<std::string> chain = {
        std::filesystem::weakly_canonical(std::filesystem::path(src)).string()};
    doc.root = LoadExtending(text, src, base_dir, 0, chain, files);
    doc.list.reset();
    if (doc.root["jobs"]) doc.list = yaml::ReadFlatList(doc.root["jobs"]);
    try {
      return ParseDocument(doc, src, files);
    } catch (const InputError& e) {
      throw files.Locate(e, src);
    }
  }
  files.Add({src, base_dir, 0, LineCount(text)});
  return ParseDocument(doc, src, files);
}

namespace {

Scenario ParseDocument(const yaml::ListDocument& doc, const std::string& src,
                       const SourceFiles& files) {
  const YAML::Node& root = doc.root;
  yaml::ExpectMap(src, root, "",
                  {"name", "extends", "robot", "table", "obstacles", "deploy_areas", "objects",
                   "behaviors", "jobs", "scheduler", "quantum_s", "rr_arrival_order", "preempt_at",
                   "rr_new_process", "connect_from", "deploy", "max_time_s"});
  Scenario s;
  s.source = src;
  s.name = root["name"] ? yaml::String(src, root["name"], "name")
                        : std::filesystem::path(src).stem().string();
  const bool has_jobs = doc.list.has_value();
  // Abstract jobs default to zero switch cost: a classic CPU-scheduling simulator.
  s.limits = RobotLimits{};
  if (has_jobs) s.limits.linear_speed_m_per_s = s.limits.angular_speed_rad_per_s = 0.0;
  if (const YAML::Node r = root["robot"]) {
    yaml::ExpectMap(src, r, "robot",
                    {"home", "linear_speed_m_per_s", "angular_speed_rad_per_s", "grasp_s",
                     "release_s", "urdf", "base", "home_joints", "srdf", "allowed_collisions",
                     "tcp", "tool_geometry", "linear_accel_m_per_s2", "angular_accel_rad_per_s2",
                     "switch_overhead_s", "joint_accel_rad_per_s2"});
    if (r["home"]) s.home = yaml::ReadPose(src, r["home"], "robot.home");
    if (r["urdf"])
      s.workcell.robot_urdf = ExistingFile(src, r["urdf"], "robot.urdf", files.DirOf(r["urdf"]));
    if (r["base"]) s.workcell.robot_base = yaml::ReadPose(src, r["base"], "robot.base");
    if (r["srdf"])
      s.workcell.robot_srdf = ExistingFile(src, r["srdf"], "robot.srdf", files.DirOf(r["srdf"]));
    if (r["home_joints"] && r["home_joints"].IsScalar()) {
      s.workcell.home_state = yaml::String(src, r["home_joints"], "robot.home_joints");
    } else if (r["home_joints"]) {
      yaml::ExpectSequence(src, r["home_joints"], "robot.home_joints");
      s.workcell.home_joints =
          yaml::Numbers(src, r["home_joints"], "robot.home_joints", r["home_joints"].size());
      for (std::size_t i = 0; i < s.workcell.home_joints.size(); ++i) {
        // Radians or metres (prismatic joints); a joint value beyond this is surely a mistake.
        yaml::InRange(src, r["home_joints"][i], fmt::format("robot.home_joints[{}]", i),
                      -input::kMaxLengthM, input::kMaxLengthM, "rad or m");
      }
    }
    if (r["allowed_collisions"]) ReadAllowedCollisions(src, r["allowed_collisions"], s.workcell);
    if (r["tcp"]) ReadTcp(src, r["tcp"], s.workcell);
    if (r["tool_geometry"]) ReadToolGeometry(src, r["tool_geometry"], s.workcell);
    if (r["linear_speed_m_per_s"]) {
      s.limits.linear_speed_m_per_s =
          yaml::InRange(src, r["linear_speed_m_per_s"], "robot.linear_speed_m_per_s",
                        input::kMinLinearSpeedMPerS, input::kMaxLinearSpeedMPerS, "m/s");
    }
    if (r["angular_speed_rad_per_s"]) {
      s.limits.angular_speed_rad_per_s =
          yaml::InRange(src, r["angular_speed_rad_per_s"], "robot.angular_speed_rad_per_s",
                        input::kMinAngularSpeedRadPerS, input::kMaxAngularSpeedRadPerS, "rad/s");
    }
    if (r["grasp_s"]) s.limits.grasp_s = yaml::Seconds(src, r["grasp_s"], "robot.grasp_s");
    if (r["release_s"]) s.limits.release_s = yaml::Seconds(src, r["release_s"], "robot.release_s");
    ReadRobotTiming(src, r, s.limits);
  }
  if (const YAML::Node t = root["table"]) {
    if (t.IsScalar() && t.as<std::string>() == "none") {
      s.workcell.table.reset();
    } else {
      s.workcell.table = ReadBox(src, t, "table", {});
      s.workcell.table->id = "table";
    }
  }
  if (const YAML::Node obs = root["obstacles"]) {
    yaml::ExpectSequence(src, obs, "obstacles");
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const std::string f = fmt::format("obstacles[{}]", i);
      s.workcell.obstacles.push_back(ReadBox(src, obs[i], f, {"id"}));
      s.workcell.obstacles.back().id =
          yaml::String(src, yaml::Required(src, obs[i], "id", f + ".id"), f + ".id");
    }
  }
  if (const YAML::Node d = root["deploy_areas"]) {
    yaml::ExpectSequence(src, d, "deploy_areas");
    for (std::size_t i = 0; i < d.size(); ++i) {
      const std::string f = fmt::format("deploy_areas[{}]", i);
      yaml::ExpectMap(src, d[i], f, {"id", "pose", "slots", "pitch_m", "stack", "surface_z_m"});
      DeployArea a;
      a.id = yaml::String(src, yaml::Required(src, d[i], "id", f + ".id"), f + ".id");
      a.pose = yaml::ReadPose(src, yaml::Required(src, d[i], "pose", f + ".pose"), f + ".pose");
      if (d[i]["slots"])
        a.slots = yaml::IntegerInRange(src, d[i]["slots"], f + ".slots", 1, kMaxDeploySlots);
      if (d[i]["pitch_m"]) a.pitch_m = yaml::Metres(src, d[i]["pitch_m"], f + ".pitch_m", 0.0);
      if (d[i]["stack"])
        a.stack = yaml::IntegerInRange(src, d[i]["stack"], f + ".stack", 1, kMaxStack);
      if (d[i]["surface_z_m"])
        a.surface_z_m = yaml::Metres(src, d[i]["surface_z_m"], f + ".surface_z_m");
      s.deploy_areas.push_back(a);
    }
  }
  std::set<std::string> ids = {"arm", "gripper"};
  if (const YAML::Node objs = root["objects"]) {
    yaml::ExpectSequence(src, objs, "objects");
    for (std::size_t i = 0; i < objs.size(); ++i) {
      const std::string f = fmt::format("objects[{}]", i);
      ScenarioObject o;
      o.resource = ParseObject(objs[i], src, f, {"arrival_s", "physics"});
      if (objs[i]["arrival_s"])
        o.arrival_s = yaml::Seconds(src, objs[i]["arrival_s"], f + ".arrival_s");
      if (const YAML::Node ph = objs[i]["physics"]) {
        const std::string pf = f + ".physics";
        yaml::ExpectMap(src, ph, pf, {"shape", "mass_kg", "friction", "restitution"});
        if (ph["shape"]) {
          const std::string shape = yaml::String(src, ph["shape"], pf + ".shape");
          using K = PhysicalProperties::ShapeKind;
          if (shape == "box") {
            o.physics.shape = K::kBox;
          } else if (shape == "cylinder") {
            o.physics.shape = K::kCylinder;
          } else if (shape == "sphere") {
            o.physics.shape = K::kSphere;
          } else {
            yaml::Fail(
                src, ph["shape"], pf + ".shape",
                fmt::format("expected box, cylinder or sphere, got {}", input::Quote(shape)));
          }
        }
        if (ph["mass_kg"]) {
          o.physics.mass_kg = yaml::Positive(src, ph["mass_kg"], pf + ".mass_kg");
          yaml::InRange(src, ph["mass_kg"], pf + ".mass_kg", 0.0, kMaxMassKg, "kg");
        }
        if (ph["friction"])
          o.physics.friction = yaml::InRange(src, ph["friction"], pf + ".friction", 0.0,
                                             kMaxFriction, "(friction coefficient)");
        if (ph["restitution"]) {
          o.physics.restitution = yaml::NonNegative(src, ph["restitution"], pf + ".restitution");
          if (o.physics.restitution > 1.0)
            yaml::Fail(src, ph["restitution"], pf + ".restitution", "expected a value in [0, 1]");
        }
      }
      if (!ids.insert(o.resource.id).second) {
        yaml::Fail(src, objs[i]["id"], f + ".id",
                   fmt::format("resource id {} used twice", input::Quote(o.resource.id)));
      }
      s.objects.push_back(o);
    }
  }
  if (const YAML::Node bs = root["behaviors"]) {
    yaml::ExpectSequence(src, bs, "behaviors");
    std::set<std::string> names;
    for (std::size_t i = 0; i < bs.size(); ++i) {
      const std::string f = fmt::format("behaviors[{}]", i);
      yaml::ExpectMap(src, bs[i], f,
                      {"file", "demo", "name", "transfer", "priority", "instance_limit",
                       "on_unstable_placement", "max_retries"});
      ScenarioBehavior sb;
      if (bs[i]["file"] && bs[i]["demo"]) {
        yaml::Fail(src, bs[i], f,
                   "give either file (a behavior file) or demo (a demonstration folder)");
      }
      if (bs[i]["demo"]) {
        // Single-shot learning on every run: demo.csv + scene.yaml in the folder.
        const std::string dir = yaml::String(src, bs[i]["demo"], f + ".demo");
        const std::filesystem::path path = std::filesystem::path(files.DirOf(bs[i]["demo"])) / dir;
        if (!std::filesystem::is_directory(path)) {
          yaml::Fail(src, bs[i]["demo"], f + ".demo",
                     fmt::format("demonstration folder {} not found", input::Quote(path.string())));
        }
        const std::string name = bs[i]["name"] ? yaml::String(src, bs[i]["name"], f + ".name")
                                               : path.filename().string();
        // The transfer representation of the learned segments (docs/learning.md): progress
        // by default, paper for the paper's own transfer frame.
        TransferRepresentation transfer = TransferRepresentation::kProgress;
        if (bs[i]["transfer"]) {
          const std::string t = yaml::String(src, bs[i]["transfer"], f + ".transfer");
          if (t == "paper") {
            transfer = TransferRepresentation::kPaper;
          } else if (t != "progress") {
            yaml::Fail(src, bs[i]["transfer"], f + ".transfer",
                       fmt::format("expected paper or progress, got {}", input::Quote(t)));
          }
        }
        sb.behavior =
            std::make_shared<const Behavior>(learning::LearnTask(path.string(), name, transfer));
        sb.source = path.string();
      } else {
        if (bs[i]["name"]) yaml::Fail(src, bs[i]["name"], f + ".name", "name goes with demo");
        if (bs[i]["transfer"])
          yaml::Fail(src, bs[i]["transfer"], f + ".transfer", "transfer goes with demo");
        const std::string file = yaml::String(
            src, yaml::Required(src, bs[i], "file", f + ".file (or demo)"), f + ".file");
        const std::filesystem::path path = std::filesystem::path(files.DirOf(bs[i]["file"])) / file;
        if (!std::filesystem::exists(path)) {
          yaml::Fail(src, bs[i]["file"], f + ".file",
                     fmt::format("behavior file {} not found", input::Quote(path.string())));
        }
        sb.behavior = std::make_shared<const Behavior>(LoadBehavior(path.string()));
        sb.source = path.string();
      }
      if (bs[i]["priority"]) sb.priority = yaml::Integer(src, bs[i]["priority"], f + ".priority");
      if (bs[i]["instance_limit"]) {
        sb.instance_limit = yaml::Integer(src, bs[i]["instance_limit"], f + ".instance_limit");
        if (sb.instance_limit < 1) {
          yaml::Fail(src, bs[i]["instance_limit"], f + ".instance_limit", "expected at least 1");
        }
      }
      if (bs[i]["on_unstable_placement"] || bs[i]["max_retries"])
        sb.behavior = std::make_shared<const Behavior>(
            WithPlacementPolicy(*sb.behavior, ReadPlacementPolicy(src, bs[i], f)));
      if (!names.insert(sb.behavior->name()).second) {
        yaml::Fail(src, bs[i], f,
                   fmt::format("behavior {} listed twice", input::Quote(sb.behavior->name())));
      }
      s.behaviors.push_back(sb);
    }
  }
  if (has_jobs) {
    if (root["behaviors"])
      throw InputError(src, doc.list->line, "jobs", "use either jobs or behaviors, not both");
    ReadJobs(src, *doc.list, s);
  }
  if (s.behaviors.empty()) yaml::Fail(src, root, "behaviors", "a scenario needs behaviors or jobs");
  if (root["scheduler"]) {
    s.scheduler = yaml::String(src, root["scheduler"], "scheduler");
    bool known = false;
    for (const char* n : kPolicyNames) known = known || s.scheduler == n;
    if (!known) {
      yaml::Fail(src, root["scheduler"], "scheduler",
                 fmt::format("unknown scheduler {}; expected one of {}", input::Quote(s.scheduler),
                             fmt::join(kPolicyNames, ", ")));
    }
  }
  if (root["quantum_s"])
    s.quantum_s = yaml::Seconds(src, root["quantum_s"], "quantum_s", input::kMinQuantumS);
  if (s.scheduler == "rr" && !(s.quantum_s > 0.0)) {
    yaml::Fail(src, root["scheduler"], "quantum_s", "scheduler rr needs quantum_s > 0");
  }
  if (root["rr_arrival_order"]) {
    const std::string o = yaml::String(src, root["rr_arrival_order"], "rr_arrival_order");
    if (o == "before_preempted") {
      s.rr_arrival_order = RrArrivalOrder::kBeforePreempted;
    } else if (o == "after_preempted") {
      s.rr_arrival_order = RrArrivalOrder::kAfterPreempted;
    } else {
      yaml::Fail(
          src, root["rr_arrival_order"], "rr_arrival_order",
          fmt::format("expected before_preempted or after_preempted, got {}", input::Quote(o)));
    }
  }
  ReadNamed(src, root, "preempt_at", PreemptAtNamed, kPreemptAtExpected, s.preempt_at);
  ReadNamed(src, root, "rr_new_process", RrNewProcessNamed, kRrNewProcessExpected,
            s.rr_new_process);
  ReadNamed(src, root, "connect_from", ConnectFromNamed, kConnectFromExpected, s.connect_from);
  ReadNamed(src, root, "deploy", DeployPolicyNamed, kDeployPolicyExpected, s.deploy);
  if (root["max_time_s"])
    s.max_time_s = yaml::PositiveSeconds(src, root["max_time_s"], "max_time_s");
  return s;
}

}  // namespace

Scenario LoadScenario(const std::string& path) {
  return ParseScenario(input::ReadTextFile(path, input::kYamlLimits), path,
                       std::filesystem::path(path).parent_path().string());
}

}  // namespace robosched
