#include "robosched/behaviors/behavior_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/yaml_fields.hpp"

namespace robosched {
namespace {

/// Placement retries beyond this are surely a mistake (each one reruns an action).
constexpr int kMaxRetries = 1000;

FeatureValue ReadFeatureValue(const YAML::Node& n) {
  // Numbers stay numbers; everything else is a string.
  const std::string& s = n.Scalar();
  std::istringstream in(s);
  in.imbue(std::locale::classic());
  double v = 0.0;
  in >> v;
  if (!in.fail() && in.eof() && std::isfinite(v)) return v;
  return s;
}

FeatureRequirement ReadFeatureRequirement(const std::string& src, const std::string& name,
                                          const YAML::Node& n, const std::string& field) {
  FeatureRequirement req;
  req.name = name;
  if (n.IsScalar()) {
    req.op = FeatureRequirement::Op::kEquals;
    req.value = ReadFeatureValue(n);
    return req;
  }
  if (n.IsMap()) {
    yaml::ExpectMap(src, n, field, {"min", "max", "one_of"});
    if (n["one_of"]) {
      if (n["min"] || n["max"]) yaml::Fail(src, n, field, "use either one_of or min/max");
      yaml::ExpectSequence(src, n["one_of"], field + ".one_of");
      req.op = FeatureRequirement::Op::kOneOf;
      for (const auto& v : n["one_of"]) {
        if (!v.IsScalar()) yaml::Fail(src, v, field + ".one_of", "expected scalar values");
        req.one_of.push_back(ReadFeatureValue(v));
      }
      if (req.one_of.empty()) yaml::Fail(src, n, field + ".one_of", "empty set");
      return req;
    }
    req.op = FeatureRequirement::Op::kRange;
    req.min = n["min"] ? yaml::Number(src, n["min"], field + ".min") : -1e300;
    req.max = n["max"] ? yaml::Number(src, n["max"], field + ".max") : 1e300;
    if (req.min > req.max) yaml::Fail(src, n, field, "min is above max");
    return req;
  }
  yaml::Fail(src, n, field, "expected a value, {min, max} or {one_of: [...]}");
}

Trajectory ReadSamples(const std::string& src, const YAML::Node& n, const std::string& field) {
  yaml::ExpectSequence(src, n, field);
  Trajectory traj;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string f = fmt::format("{}[{}] (t, x, y, z, qw, qx, qy, qz, gripper)", field, i);
    const auto v = yaml::Numbers(src, n[i], f, 9);
    input::CheckSeconds(v[0], src, yaml::Line(n[i][0]), fmt::format("{}[{}][0] (t)", field, i),
                        -input::kMaxInputSeconds);
    for (std::size_t k = 1; k <= 3; ++k) {
      input::CheckRange(v[k], -input::kMaxLengthM, input::kMaxLengthM, src, yaml::Line(n[i][k]),
                        fmt::format("{}[{}][{}] ({})", field, i, k, "xyz"[k - 1]), "m");
    }
    const double qn = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (qn < 1e-12) yaml::Fail(src, n[i], f, "quaternion of norm 0");
    TrajectorySample s;
    s.t_s = v[0];
    // A quaternion already of unit norm is kept as written, so SaveBehavior's 17 digits load
    // back bit for bit (normalising again can move a coefficient by an ulp).
    s.pose.position = Eigen::Vector3d(v[1], v[2], v[3]);
    s.pose.orientation = Eigen::Quaterniond(v[4], v[5], v[6], v[7]);
    if (std::abs(qn - 1.0) > 1e-12) s.pose.orientation.normalize();
    s.gripper = v[8];
    if (!traj.samples.empty() && s.t_s < traj.samples.back().t_s) {
      yaml::Fail(src, n[i], f, "sample times must not decrease");
    }
    traj.samples.push_back(s);
  }
  return traj;
}

/// transfer: paper (default, also when absent) | progress with exit, entry (m, in the frames of
/// from / to) and length_m.
void ReadTransferRepresentation(const std::string& src, const YAML::Node& frame,
                                const std::string& field, FrameSpec& spec) {
  const bool progress_fields = frame["exit"] || frame["entry"] || frame["length_m"];
  if (!frame["transfer"]) {
    if (progress_fields) {
      yaml::Fail(src, frame, field, "exit, entry and length_m go with transfer: progress");
    }
    return;
  }
  const std::string v = yaml::String(src, frame["transfer"], field + ".transfer");
  if (v == "paper") {
    if (progress_fields) {
      yaml::Fail(src, frame, field, "exit, entry and length_m go with transfer: progress");
    }
    spec.transfer = TransferRepresentation::kPaper;
    return;
  }
  if (v != "progress") {
    yaml::Fail(src, frame["transfer"], field + ".transfer",
               fmt::format("expected paper or progress, got '{}'", v));
  }
  spec.transfer = TransferRepresentation::kProgress;
  auto point = [&](const char* key) {
    const auto p = yaml::Numbers(src, yaml::Required(src, frame, key, field + "." + key),
                                 field + "." + key, 3);
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  spec.exit = point("exit");
  spec.entry = point("entry");
  spec.length_m = yaml::NonNegative(
      src, yaml::Required(src, frame, "length_m", field + ".length_m"), field + ".length_m");
}

Action ReadAction(const std::string& src, const YAML::Node& n, const std::string& field) {
  yaml::ExpectMap(src, n, field, {"frame", "samples", "tools", "duration_s"});
  Action a;
  if (n["duration_s"]) {
    a.fixed_duration_s = yaml::Seconds(src, n["duration_s"], field + ".duration_s");
    if (n["samples"] || n["frame"]) {
      yaml::Fail(src, n, field, "an abstract action (duration_s) has no frame or samples");
    }
    return a;
  }
  const YAML::Node frame = yaml::Required(src, n, "frame", field + ".frame");
  yaml::ExpectMap(src, frame, field + ".frame",
                  {"kind", "object", "from", "to", "from_hull_m", "to_hull_m", "transfer", "exit",
                   "entry", "length_m"});
  const std::string kind = yaml::String(
      src, yaml::Required(src, frame, "kind", field + ".frame.kind"), field + ".frame.kind");
  if (kind == "world") {
    a.frame.kind = FrameSpec::Kind::kWorld;
  } else if (kind == "object") {
    a.frame.kind = FrameSpec::Kind::kObject;
    a.frame.from = yaml::String(src, yaml::Required(src, frame, "object", field + ".frame.object"),
                                field + ".frame.object");
  } else if (kind == "transfer") {
    a.frame.kind = FrameSpec::Kind::kTransfer;
    a.frame.from = yaml::String(src, yaml::Required(src, frame, "from", field + ".frame.from"),
                                field + ".frame.from");
    a.frame.to = yaml::String(src, yaml::Required(src, frame, "to", field + ".frame.to"),
                              field + ".frame.to");
    a.frame.from_hull_m = frame["from_hull_m"] ? yaml::Metres(src, frame["from_hull_m"],
                                                              field + ".frame.from_hull_m", 0.0)
                                               : 0.0;
    a.frame.to_hull_m = frame["to_hull_m"]
                            ? yaml::Metres(src, frame["to_hull_m"], field + ".frame.to_hull_m", 0.0)
                            : 0.0;
    ReadTransferRepresentation(src, frame, field + ".frame", a.frame);
  } else {
    yaml::Fail(src, frame["kind"], field + ".frame.kind",
               fmt::format("expected world, object or transfer, got {}", input::Quote(kind)));
  }
  a.segment =
      ReadSamples(src, yaml::Required(src, n, "samples", field + ".samples"), field + ".samples");
  if (a.segment.empty())
    yaml::Fail(src, n["samples"], field + ".samples", "expected at least one sample");
  if (n["tools"]) {
    yaml::ExpectSequence(src, n["tools"], field + ".tools");
    for (std::size_t i = 0; i < n["tools"].size(); ++i) {
      const YAML::Node t = n["tools"][i];
      const std::string tf = fmt::format("{}.tools[{}]", field, i);
      yaml::ExpectMap(src, t, tf, {"sample", "command", "object"});
      ToolCommand tc;
      const int s =
          yaml::Integer(src, yaml::Required(src, t, "sample", tf + ".sample"), tf + ".sample");
      if (s < 0 || static_cast<std::size_t>(s) >= a.segment.size()) {
        yaml::Fail(src, t["sample"], tf + ".sample",
                   fmt::format("expected a sample index in [0, {}]", a.segment.size() - 1));
      }
      tc.sample = static_cast<std::size_t>(s);
      const std::string cmd =
          yaml::String(src, yaml::Required(src, t, "command", tf + ".command"), tf + ".command");
      if (cmd == "open") {
        tc.kind = ToolCommand::Kind::kOpen;
      } else if (cmd == "close") {
        tc.kind = ToolCommand::Kind::kClose;
      } else {
        yaml::Fail(src, t["command"], tf + ".command",
                   fmt::format("expected open or close, got {}", input::Quote(cmd)));
      }
      if (t["object"]) tc.object = yaml::String(src, t["object"], tf + ".object");
      a.tools.push_back(tc);
    }
  }
  return a;
}

void EmitValue(YAML::Emitter& out, const FeatureValue& v) {
  if (const double* d = std::get_if<double>(&v)) {
    out << fmt::format("{}", *d);
  } else {
    out << YAML::DoubleQuoted << std::get<std::string>(v);
  }
}

void EmitCondition(YAML::Emitter& out, const Condition& c) {
  out << YAML::Flow << YAML::BeginMap;
  if (!c.ref.empty()) out << YAML::Key << "ref" << YAML::Value << c.ref;
  out << YAML::Key << "type" << YAML::Value << c.type;
  if (!c.features.empty()) {
    out << YAML::Key << "features" << YAML::Value << YAML::BeginMap;
    for (const auto& f : c.features) {
      out << YAML::Key << f.name << YAML::Value;
      switch (f.op) {
        case FeatureRequirement::Op::kEquals:
          EmitValue(out, f.value);
          break;
        case FeatureRequirement::Op::kRange:
          out << YAML::BeginMap << YAML::Key << "min" << YAML::Value << fmt::format("{}", f.min)
              << YAML::Key << "max" << YAML::Value << fmt::format("{}", f.max) << YAML::EndMap;
          break;
        case FeatureRequirement::Op::kOneOf:
          out << YAML::BeginMap << YAML::Key << "one_of" << YAML::Value << YAML::BeginSeq;
          for (const auto& v : f.one_of) EmitValue(out, v);
          out << YAML::EndSeq << YAML::EndMap;
          break;
      }
    }
    out << YAML::EndMap;
  }
  if (!c.applied.empty()) {
    out << YAML::Key << "applied" << YAML::Value << YAML::BeginMap;
    for (const auto& a : c.applied) {
      out << YAML::Key << a.behavior << YAML::Value << YAML::BeginMap;
      if (a.at_least > 0) out << YAML::Key << "at_least" << YAML::Value << a.at_least;
      if (a.at_most) out << YAML::Key << "at_most" << YAML::Value << *a.at_most;
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

}  // namespace

Condition ParseCondition(const YAML::Node& n, const std::string& src, const std::string& field) {
  yaml::ExpectMap(src, n, field, {"ref", "type", "features", "applied"});
  Condition c;
  if (n["ref"]) c.ref = yaml::String(src, n["ref"], field + ".ref");
  c.type = yaml::String(src, yaml::Required(src, n, "type", field + ".type"), field + ".type");
  if (n["features"]) {
    if (!n["features"].IsMap())
      yaml::Fail(src, n["features"], field + ".features", "expected a map");
    for (const auto& kv : n["features"]) {
      const std::string name = kv.first.Scalar();
      c.features.push_back(
          ReadFeatureRequirement(src, name, kv.second, field + ".features." + name));
    }
  }
  if (n["applied"]) {
    if (!n["applied"].IsMap()) yaml::Fail(src, n["applied"], field + ".applied", "expected a map");
    for (const auto& kv : n["applied"]) {
      const std::string name = kv.first.Scalar();
      const std::string af = field + ".applied." + name;
      yaml::ExpectMap(src, kv.second, af, {"at_least", "at_most"});
      AppliedRequirement a;
      a.behavior = name;
      if (kv.second["at_least"])
        a.at_least = yaml::Integer(src, kv.second["at_least"], af + ".at_least");
      if (kv.second["at_most"])
        a.at_most = yaml::Integer(src, kv.second["at_most"], af + ".at_most");
      if (a.at_least < 0 || (a.at_most && *a.at_most < 0))
        yaml::Fail(src, kv.second, af, "counts must be >= 0");
      if (a.at_most && *a.at_most < a.at_least)
        yaml::Fail(src, kv.second, af, "at_most is below at_least");
      c.applied.push_back(a);
    }
  }
  return c;
}

Behavior ParseBehaviorNode(const YAML::Node& root, const std::string& src) {
  yaml::ExpectMap(src, root, "",
                  {"behavior", "states", "initial", "final", "transitions", "on_unstable_placement",
                   "max_retries", "max_speed"});
  const std::string name =
      yaml::String(src, yaml::Required(src, root, "behavior", "behavior"), "behavior");
  BehaviorBuilder builder(name);
  const YAML::Node states = yaml::Required(src, root, "states", "states");
  yaml::ExpectSequence(src, states, "states");
  std::vector<std::string> state_names;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const std::string s = yaml::String(src, states[i], fmt::format("states[{}]", i));
    for (const auto& prev : state_names) {
      if (prev == s)
        yaml::Fail(src, states[i], fmt::format("states[{}]", i),
                   fmt::format("state {} declared twice", input::Quote(s)));
    }
    state_names.push_back(s);
  }
  if (state_names.empty()) yaml::Fail(src, states, "states", "expected at least two states");
  auto state_index = [&](const YAML::Node& n, const std::string& field) -> std::size_t {
    const std::string s = yaml::String(src, n, field);
    for (std::size_t i = 0; i < state_names.size(); ++i) {
      if (state_names[i] == s) return i;
    }
    yaml::Fail(src, n, field, fmt::format("unknown state {}", input::Quote(s)));
  };
  std::vector<bool> finals(state_names.size(), false);
  const YAML::Node fin = yaml::Required(src, root, "final", "final");
  if (fin.IsScalar()) {
    finals[state_index(fin, "final")] = true;
  } else {
    yaml::ExpectSequence(src, fin, "final");
    for (std::size_t i = 0; i < fin.size(); ++i)
      finals[state_index(fin[i], fmt::format("final[{}]", i))] = true;
  }
  for (std::size_t i = 0; i < state_names.size(); ++i) builder.AddState(state_names[i], finals[i]);
  const std::size_t initial =
      state_index(yaml::Required(src, root, "initial", "initial"), "initial");
  if (finals[initial])
    yaml::Fail(src, root["initial"], "initial", "the initial state must not be final");
  builder.SetInitial(initial);
  PlacementPolicy policy;
  if (const YAML::Node n = root["on_unstable_placement"]) {
    const std::string v = yaml::String(src, n, "on_unstable_placement");
    if (v == "fail") {
      policy.on_unstable = UnstablePlacementPolicy::kFail;
    } else if (v == "retry") {
      policy.on_unstable = UnstablePlacementPolicy::kRetry;
      policy.max_retries = 1;
    } else if (v == "continue") {
      policy.on_unstable = UnstablePlacementPolicy::kContinue;
    } else {
      yaml::Fail(src, n, "on_unstable_placement",
                 fmt::format("expected fail, retry or continue, got {}", input::Quote(v)));
    }
  }
  if (const YAML::Node n = root["max_retries"]) {
    if (policy.on_unstable != UnstablePlacementPolicy::kRetry)
      yaml::Fail(src, n, "max_retries", "only allowed with on_unstable_placement: retry");
    policy.max_retries = yaml::IntegerInRange(src, n, "max_retries", 1, kMaxRetries);
  }
  builder.SetPlacementPolicy(policy);
  if (const YAML::Node n = root["max_speed"]) {
    yaml::ExpectMap(src, n, "max_speed", {"linear_mps", "angular_rps"});
    SpeedLimit limit;
    if (n["linear_mps"])
      limit.linear_mps = yaml::Positive(src, n["linear_mps"], "max_speed.linear_mps");
    if (n["angular_rps"]) {
      limit.angular_rps = yaml::Positive(src, n["angular_rps"], "max_speed.angular_rps");
    }
    builder.SetMaxSpeed(limit);
  }
  const YAML::Node ts = yaml::Required(src, root, "transitions", "transitions");
  yaml::ExpectSequence(src, ts, "transitions");
  double total_s = 0.0;
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const std::string tf = fmt::format("transitions[{}]", i);
    const YAML::Node t = ts[i];
    yaml::ExpectMap(src, t, tf, {"from", "to", "conditions", "action"});
    Transition tr;
    tr.from = state_index(yaml::Required(src, t, "from", tf + ".from"), tf + ".from");
    tr.to = state_index(yaml::Required(src, t, "to", tf + ".to"), tf + ".to");
    if (finals[tr.from])
      yaml::Fail(src, t["from"], tf + ".from", "a final state has no outgoing transition");
    const YAML::Node conds = yaml::Required(src, t, "conditions", tf + ".conditions");
    yaml::ExpectSequence(src, conds, tf + ".conditions");
    for (std::size_t k = 0; k < conds.size(); ++k) {
      tr.conditions.push_back(
          ParseCondition(conds[k], src, fmt::format("{}.conditions[{}]", tf, k)));
      for (std::size_t j = 0; j + 1 < tr.conditions.size(); ++j) {
        if (!tr.conditions.back().ref.empty() && tr.conditions[j].ref == tr.conditions.back().ref) {
          yaml::Fail(src, conds[k], fmt::format("{}.conditions[{}].ref", tf, k),
                     fmt::format("ref {} used twice in one transition",
                                 input::Quote(tr.conditions.back().ref)));
        }
      }
    }
    tr.action = ReadAction(src, yaml::Required(src, t, "action", tf + ".action"), tf + ".action");
    auto has_ref = [&](const std::string& r) {
      for (const auto& c : tr.conditions) {
        if (c.ref == r) return true;
      }
      return false;
    };
    const FrameSpec& fs = tr.action.frame;
    if (!tr.action.IsAbstract() && fs.kind != FrameSpec::Kind::kWorld) {
      if (!has_ref(fs.from)) {
        yaml::Fail(src, t["action"]["frame"], tf + ".action.frame",
                   fmt::format("frame object {} is not the ref of a condition of this transition",
                               input::Quote(fs.from)));
      }
      if (fs.kind == FrameSpec::Kind::kTransfer && !has_ref(fs.to)) {
        yaml::Fail(src, t["action"]["frame"], tf + ".action.frame.to",
                   fmt::format("frame object {} is not the ref of a condition of this transition",
                               input::Quote(fs.to)));
      }
    }
    for (std::size_t k = 0; k < tr.action.tools.size(); ++k) {
      const auto& tc = tr.action.tools[k];
      if (!tc.object.empty() && !has_ref(tc.object)) {
        yaml::Fail(src, t["action"]["tools"][k], fmt::format("{}.action.tools[{}].object", tf, k),
                   fmt::format("{} is not the ref of a condition of this transition",
                               input::Quote(tc.object)));
      }
    }
    // The simulator adds action times up in integer nanoseconds (SJF's job length): the sum of
    // all demonstrated or fixed durations must stay within the limit of one time.
    const double span = tr.action.IsAbstract() ? *tr.action.fixed_duration_s
                                               : tr.action.segment.samples.back().t_s -
                                                     tr.action.segment.samples[0].t_s;
    total_s += span;
    if (total_s > input::kMaxInputSeconds) {
      yaml::Fail(src, t["action"], tf + ".action",
                 fmt::format("the actions of behavior {} up to here last {} s together, more than "
                             "the limit of {} s (100 years)",
                             input::Quote(name), total_s, input::kMaxInputSeconds));
    }
    builder.AddTransition(std::move(tr));
  }
  try {
    return std::move(builder).Build();
  } catch (const std::invalid_argument& e) {
    throw InputError(src, yaml::Line(root), "behavior", e.what());
  }
}

Behavior ParseBehavior(const std::string& yaml_text, const std::string& source) {
  return ParseBehaviorNode(yaml::LoadText(yaml_text, source), source);
}

Behavior LoadBehavior(const std::string& path) {
  return ParseBehaviorNode(yaml::LoadFile(path), path);
}

std::string SaveBehavior(const Behavior& b) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "behavior" << YAML::Value << b.name();
  out << YAML::Key << "states" << YAML::Value << YAML::Flow << b.states();
  out << YAML::Key << "initial" << YAML::Value << b.states()[b.initial_state()];
  std::vector<std::string> finals;
  for (std::size_t i = 0; i < b.states().size(); ++i) {
    if (b.IsFinal(i)) finals.push_back(b.states()[i]);
  }
  out << YAML::Key << "final" << YAML::Value << YAML::Flow << finals;
  const PlacementPolicy& policy = b.placement_policy();
  if (policy.on_unstable != UnstablePlacementPolicy::kFail) {
    out << YAML::Key << "on_unstable_placement" << YAML::Value << ToString(policy.on_unstable);
    if (policy.on_unstable == UnstablePlacementPolicy::kRetry)
      out << YAML::Key << "max_retries" << YAML::Value << policy.max_retries;
  }
  if (b.max_speed().linear_mps || b.max_speed().angular_rps) {
    out << YAML::Key << "max_speed" << YAML::Value << YAML::Flow << YAML::BeginMap;
    if (b.max_speed().linear_mps) {
      out << YAML::Key << "linear_mps" << YAML::Value
          << fmt::format("{}", *b.max_speed().linear_mps);
    }
    if (b.max_speed().angular_rps) {
      out << YAML::Key << "angular_rps" << YAML::Value
          << fmt::format("{}", *b.max_speed().angular_rps);
    }
    out << YAML::EndMap;
  }
  out << YAML::Key << "transitions" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : b.transitions()) {
    out << YAML::BeginMap;
    out << YAML::Key << "from" << YAML::Value << b.states()[t.from];
    out << YAML::Key << "to" << YAML::Value << b.states()[t.to];
    out << YAML::Key << "conditions" << YAML::Value << YAML::BeginSeq;
    for (const auto& c : t.conditions) EmitCondition(out, c);
    out << YAML::EndSeq;
    out << YAML::Key << "action" << YAML::Value << YAML::BeginMap;
    const Action& a = t.action;
    if (a.IsAbstract()) {
      out << YAML::Key << "duration_s" << YAML::Value << fmt::format("{}", *a.fixed_duration_s);
    } else {
      out << YAML::Key << "frame" << YAML::Value << YAML::Flow << YAML::BeginMap;
      switch (a.frame.kind) {
        case FrameSpec::Kind::kWorld:
          out << YAML::Key << "kind" << YAML::Value << "world";
          break;
        case FrameSpec::Kind::kObject:
          out << YAML::Key << "kind" << YAML::Value << "object" << YAML::Key << "object"
              << YAML::Value << a.frame.from;
          break;
        case FrameSpec::Kind::kTransfer:
          out << YAML::Key << "kind" << YAML::Value << "transfer" << YAML::Key << "from"
              << YAML::Value << a.frame.from << YAML::Key << "to" << YAML::Value << a.frame.to
              << YAML::Key << "from_hull_m" << YAML::Value << fmt::format("{}", a.frame.from_hull_m)
              << YAML::Key << "to_hull_m" << YAML::Value << fmt::format("{}", a.frame.to_hull_m);
          if (a.frame.transfer == TransferRepresentation::kProgress) {
            out << YAML::Key << "transfer" << YAML::Value << "progress";
            for (const auto& [key, v] :
                 {std::pair<const char*, const Eigen::Vector3d&>{"exit", a.frame.exit},
                  {"entry", a.frame.entry}}) {
              out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq
                  << fmt::format("{}", v.x()) << fmt::format("{}", v.y())
                  << fmt::format("{}", v.z()) << YAML::EndSeq;
            }
            out << YAML::Key << "length_m" << YAML::Value << fmt::format("{}", a.frame.length_m);
          } else {
            out << YAML::Key << "transfer" << YAML::Value << "paper";
          }
          break;
      }
      out << YAML::EndMap;
      out << YAML::Key << "samples" << YAML::Value << YAML::BeginSeq;
      for (const auto& s : a.segment.samples) {
        const auto& p = s.pose.position;
        const auto& q = s.pose.orientation;
        // 17 significant digits round-trip a double exactly.
        out << YAML::Flow << YAML::BeginSeq;
        for (double v : {s.t_s, p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), s.gripper}) {
          out << fmt::format("{:.17g}", v);
        }
        out << YAML::EndSeq;
      }
      out << YAML::EndSeq;
      if (!a.tools.empty()) {
        out << YAML::Key << "tools" << YAML::Value << YAML::BeginSeq;
        for (const auto& tc : a.tools) {
          out << YAML::Flow << YAML::BeginMap << YAML::Key << "sample" << YAML::Value << tc.sample
              << YAML::Key << "command" << YAML::Value
              << (tc.kind == ToolCommand::Kind::kOpen ? "open" : "close");
          if (!tc.object.empty()) out << YAML::Key << "object" << YAML::Value << tc.object;
          out << YAML::EndMap;
        }
        out << YAML::EndSeq;
      }
    }
    out << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace robosched
