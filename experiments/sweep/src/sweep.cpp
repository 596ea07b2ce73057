#include "robosched/sweep/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

#include "robosched/behaviors/yaml_fields.hpp"
#include "robosched/common/csv_writer.hpp"
#include "robosched/common/random.hpp"

namespace robosched::sweep {

std::uint64_t PointRngSeed(std::uint64_t base_seed, std::uint64_t seed) {
  return DeriveSeed(base_seed, seed);
}

std::string ArrivalPattern::Label() const {
  switch (kind) {
    case ArrivalKind::kBase:
      return "base";
    case ArrivalKind::kStart:
      return "start";
    case ArrivalKind::kEvery:
      return fmt::format("every:{}", value);
    case ArrivalKind::kPoisson:
      return fmt::format("poisson:{}", value);
  }
  return "?";
}

const std::vector<Column>& Columns() {
  static const std::vector<Column> kColumns = {
      {"point", "INTEGER", true},
      {"scheduler", "TEXT", true},
      {"quantum_s", "REAL", true},
      {"priorities", "TEXT", true},
      {"arrival", "TEXT", true},
      {"speed_factor", "REAL", true},
      {"switch_cost_factor", "REAL", true},
      {"instances", "INTEGER", true},
      {"seed", "INTEGER", true},
      {"outcome", "TEXT", false},
      {"processes", "INTEGER", false},
      {"total_s", "REAL", false},
      {"context_switches", "INTEGER", false},
      {"task_motion_s", "REAL", false},
      {"switch_motion_s", "REAL", false},
      {"events", "INTEGER", false},
      {"mean_flow_s", "REAL", false},
      {"mean_wait_s", "REAL", false},
      {"mean_ready_total_s", "REAL", false},
      {"mean_active_s", "REAL", false},
      {"mean_preemptions", "REAL", false},
      {"max_flow_s", "REAL", false},
  };
  return kColumns;
}

namespace {

/// Where option columns go: after `seed`, before the metrics.
constexpr std::size_t kOptionColumnsAt = 9;

/// An OptionAxes() entry for an enum field of Scenario with its XNamed(name) parser.
template <auto Field, auto Named>
OptionAxis EnumOption(const char* name, std::vector<std::string_view> accepted) {
  return {name, std::move(accepted), [](Scenario& s, std::string_view v) { s.*Field = *Named(v); },
          [](const Scenario& s) { return ToString(s.*Field); }};
}

}  // namespace

const std::vector<OptionAxis>& OptionAxes() {
  // One entry per enum-valued scenario option: the key, the accepted names, the Scenario field
  // and its parser (docs/sweeps.md, "Model options"). New options are added at the end, so
  // that the columns and point indices of existing sweeps stay as they are.
  static const std::vector<OptionAxis> kAxes = {
      EnumOption<&Scenario::preempt_at, &PreemptAtNamed>(
          "preempt_at", {"instant", "segment_end", "gripper_empty"}),
      EnumOption<&Scenario::rr_new_process, &RrNewProcessNamed>("rr_new_process", {"tail", "head"}),
      EnumOption<&Scenario::connect_from, &ConnectFromNamed>("connect_from", {"home", "current"}),
      EnumOption<&Scenario::deploy, &DeployPolicyNamed>("deploy", {"fixed_row", "nearest_free"}),
  };
  return kAxes;
}

std::vector<Column> ColumnsWith(const std::vector<const OptionAxis*>& options) {
  std::vector<Column> out = Columns();
  std::vector<Column> extra;
  for (const OptionAxis* a : options) extra.push_back({a->name, "TEXT", true});
  out.insert(out.begin() + kOptionColumnsAt, extra.begin(), extra.end());
  return out;
}

std::vector<Column> ColumnsOfHeader(const std::vector<std::string>& header) {
  const auto& base = Columns();
  std::vector<const OptionAxis*> options;
  std::size_t i = kOptionColumnsAt;
  for (const OptionAxis& a : OptionAxes()) {
    if (i < header.size() && header[i] == a.name) {
      options.push_back(&a);
      ++i;
    }
  }
  if (header.size() != base.size() + options.size()) return {};
  std::vector<Column> columns = ColumnsWith(options);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (header[c] != columns[c].name) return {};
  }
  return columns;
}

std::string CsvHeader(const std::vector<Column>& columns) {
  CsvWriter h;
  for (const auto& c : columns) h.Field(c.name);
  return h.EndRow().Take();
}

std::string CsvHeader() { return CsvHeader(Columns()); }

namespace {

/// Moves that cost `factor` times the straight-line model's: the context-switch moves (deploy,
/// regrasp, restore) and the approach moves between segments. Task steps are unchanged.
class ScaledMoveModel final : public MotionModel {
 public:
  ScaledMoveModel(RobotLimits limits, double factor) : base_(limits), factor_(factor) {}

 protected:
  SimTime DoMoveDuration(const Pose& from, const Pose& to) const override {
    return SimTime::Nanoseconds(
        std::llround(static_cast<double>(base_.MoveDuration(from, to).ns()) * factor_));
  }
  SimTime DoStepDuration(const Pose& from, const Pose& to, double demo_dt_s) const override {
    return base_.StepDuration(from, to, demo_dt_s);
  }

 private:
  StraightLineMotionModel base_;
  double factor_;
};

/// Jobs model: every dispatch of a process onto the robot costs a fixed time (its one free
/// move, the restore move); abstract actions take their burst time and never ask for steps.
class DispatchCostModel final : public MotionModel {
 public:
  explicit DispatchCostModel(SimTime cost) : cost_(cost) {}

 protected:
  SimTime DoMoveDuration(const Pose&, const Pose&) const override { return cost_; }
  SimTime DoStepDuration(const Pose&, const Pose&, double) const override {
    return SimTime::Zero();
  }

 private:
  SimTime cost_;
};

std::uint64_t Fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "(file)", "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A number axis: a number, a list of numbers, or a range {from, to, step} (to inclusive).
/// `positive` refuses values <= 0, else values < 0 are refused.
std::vector<double> NumberAxis(const std::string& src, const YAML::Node& n, const std::string& f,
                               bool positive) {
  auto one = [&](const YAML::Node& v, const std::string& field) {
    return positive ? yaml::Positive(src, v, field) : yaml::NonNegative(src, v, field);
  };
  std::vector<double> out;
  if (n.IsScalar()) {
    out.push_back(one(n, f));
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(one(n[i], fmt::format("{}[{}]", f, i)));
  } else if (n.IsMap()) {
    yaml::ExpectMap(src, n, f, {"from", "to", "step"});
    const double from = one(yaml::Required(src, n, "from", f + ".from"), f + ".from");
    const double to = one(yaml::Required(src, n, "to", f + ".to"), f + ".to");
    const double step =
        yaml::Positive(src, yaml::Required(src, n, "step", f + ".step"), f + ".step");
    if (from > to) {
      yaml::Fail(src, n, f, fmt::format("empty range: from {} is above to {}", from, to));
    }
    const double count = std::floor((to - from) / step + 1e-9) + 1.0;
    if (count > 1e7) yaml::Fail(src, n, f, "a range of more than 10^7 values");
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(count); ++k) {
      // Rounded to 12 significant digits so that 0.1 steps print as 0.3, not 0.30000000000000004.
      const double v = from + static_cast<double>(k) * step;
      out.push_back(std::stod(fmt::format("{:.12g}", v)));
    }
  } else {
    yaml::Fail(src, n, f, "expected a number, a list of numbers or {from, to, step}");
  }
  if (out.empty()) yaml::Fail(src, n, f, "expected at least one value (the list is empty)");
  return out;
}

/// An integer axis: an integer, a list, {from, to[, step]} (to inclusive) or, if `count_ok`,
/// {count: N} meaning 0..N-1. Values below `min` are refused.
std::vector<std::int64_t> IntegerAxis(const std::string& src, const YAML::Node& n,
                                      const std::string& f, std::int64_t min, bool count_ok) {
  auto one = [&](const YAML::Node& v, const std::string& field) {
    const std::int64_t x = yaml::Integer(src, v, field);
    if (x < min) yaml::Fail(src, v, field, fmt::format("expected an integer >= {}", min));
    return x;
  };
  std::vector<std::int64_t> out;
  if (n.IsScalar()) {
    out.push_back(one(n, f));
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(one(n[i], fmt::format("{}[{}]", f, i)));
  } else if (n.IsMap() && count_ok && n["count"]) {
    yaml::ExpectMap(src, n, f, {"count"});
    const std::int64_t c = yaml::Integer(src, n["count"], f + ".count");
    if (c < 1) yaml::Fail(src, n["count"], f + ".count", "expected a count >= 1 (empty range)");
    for (std::int64_t k = 0; k < c; ++k) out.push_back(k);
  } else if (n.IsMap()) {
    yaml::ExpectMap(src, n, f, {"from", "to", "step"});
    const std::int64_t from = one(yaml::Required(src, n, "from", f + ".from"), f + ".from");
    const std::int64_t to = one(yaml::Required(src, n, "to", f + ".to"), f + ".to");
    const std::int64_t step = n["step"] ? yaml::Integer(src, n["step"], f + ".step") : 1;
    if (step < 1) yaml::Fail(src, n["step"], f + ".step", "expected a step >= 1");
    if (from > to) {
      yaml::Fail(src, n, f, fmt::format("empty range: from {} is above to {}", from, to));
    }
    if ((to - from) / step >= 10'000'000) yaml::Fail(src, n, f, "a range of more than 10^7 values");
    for (std::int64_t v = from; v <= to; v += step) out.push_back(v);
  } else {
    yaml::Fail(src, n, f,
               count_ok ? "expected an integer, a list, {from, to, step} or {count: N}"
                        : "expected an integer, a list or {from, to, step}");
  }
  if (out.empty()) yaml::Fail(src, n, f, "expected at least one value (the list is empty)");
  return out;
}

ArrivalPattern ReadArrival(const std::string& src, const YAML::Node& n, const std::string& f) {
  ArrivalPattern a;
  if (n.IsScalar()) {
    const std::string s = yaml::String(src, n, f);
    if (s == "base") {
      a.kind = ArrivalKind::kBase;
    } else if (s == "start") {
      a.kind = ArrivalKind::kStart;
    } else {
      yaml::Fail(src, n, f,
                 fmt::format("unknown arrival pattern '{}'; expected base, start, {{every_s: N}} "
                             "or {{poisson_per_s: RATE}}",
                             s));
    }
    return a;
  }
  if (!n.IsMap()) {
    yaml::Fail(src, n, f, "expected base, start, {every_s: N} or {poisson_per_s: RATE}");
  }
  yaml::ExpectMap(src, n, f, {"every_s", "poisson_per_s"});
  if (n["every_s"] && n["poisson_per_s"]) yaml::Fail(src, n, f, "give every_s or poisson_per_s");
  if (n["every_s"]) {
    a.kind = ArrivalKind::kEvery;
    a.value = yaml::NonNegative(src, n["every_s"], f + ".every_s");
  } else if (n["poisson_per_s"]) {
    a.kind = ArrivalKind::kPoisson;
    a.value = yaml::Positive(src, n["poisson_per_s"], f + ".poisson_per_s");
  } else {
    yaml::Fail(src, n, f, "expected every_s or poisson_per_s");
  }
  return a;
}

/// Refuses keys of `axes` that are neither a built-in axis nor an option of OptionAxes().
void CheckAxisKeys(const std::string& src, const YAML::Node& axes) {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> v = {"scheduler",    "quantum_s",          "priorities", "arrival",
                                  "speed_factor", "switch_cost_factor", "instances",  "seeds"};
    for (const OptionAxis& a : OptionAxes()) v.push_back(a.name);
    return v;
  }();
  if (!axes.IsMap()) yaml::Fail(src, axes, "axes", "expected a map");
  for (const auto& kv : axes) {
    const std::string key = kv.first.Scalar();
    if (std::find(kNames.begin(), kNames.end(), key) == kNames.end()) {
      throw InputError(src, yaml::Line(kv.first), "axes." + key,
                       fmt::format("unknown field; expected one of: {}", fmt::join(kNames, ", ")));
    }
  }
}

/// An option axis: one accepted name or a list of them.
std::vector<std::string_view> ReadOptionAxis(const std::string& src, const YAML::Node& n,
                                             const OptionAxis& ax) {
  const std::string f = std::string("axes.") + ax.name;
  std::vector<std::string_view> out;
  auto one = [&](const YAML::Node& v, const std::string& field) {
    const std::string s = yaml::String(src, v, field);
    const auto it = std::find(ax.accepted.begin(), ax.accepted.end(), s);
    if (it == ax.accepted.end()) {
      yaml::Fail(src, v, field,
                 fmt::format("unknown {} '{}'; expected one of {}", ax.name, s,
                             fmt::join(ax.accepted, ", ")));
    }
    out.push_back(*it);
  };
  if (n.IsScalar()) {
    one(n, f);
  } else {
    yaml::ExpectSequence(src, n, f);
    if (n.size() == 0) yaml::Fail(src, n, f, "expected at least one value (the list is empty)");
    for (std::size_t i = 0; i < n.size(); ++i) one(n[i], fmt::format("{}[{}]", f, i));
  }
  return out;
}

/// The k-th (0-based) lexicographic permutation of 1..n.
std::vector<int> KthPermutation(std::size_t n, std::uint64_t k) {
  std::vector<int> pool(n);
  std::iota(pool.begin(), pool.end(), 1);
  std::vector<std::uint64_t> fact(n + 1, 1);
  for (std::size_t i = 1; i <= n; ++i) fact[i] = fact[i - 1] * i;
  std::vector<int> out;
  out.reserve(n);
  for (std::size_t i = n; i > 0; --i) {
    const std::uint64_t f = fact[i - 1];
    const std::size_t d = static_cast<std::size_t>(k / f);
    k %= f;
    out.push_back(pool[d]);
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(d));
  }
  return out;
}

}  // namespace

std::shared_ptr<const Sweep> Sweep::Load(const std::string& path) {
  const std::string text = ReadFile(path);
  const std::string& src = path;
  const YAML::Node root = yaml::LoadText(text, src);
  yaml::ExpectMap(
      src, root, "",
      {"name", "base", "base_seed", "task_objects", "jitter", "jobs_switch_cost_s", "axes"});
  auto sw = std::make_shared<Sweep>();
  sw->source_ = path;
  sw->text_ = text;
  sw->name_ = root["name"] ? yaml::String(src, root["name"], "name")
                           : std::filesystem::path(path).stem().string();
  if (sw->name_.empty() || sw->name_.find_first_of(",\"\n\r") != std::string::npos)
    yaml::Fail(src, root["name"], "name", "expected a non-empty name without commas or quotes");
  sw->id_ = fmt::format("{}-{:016x}", sw->name_, Fnv1a(text));
  if (root["base_seed"]) {
    const std::string s = yaml::String(src, root["base_seed"], "base_seed");
    try {
      std::size_t used = 0;
      sw->base_seed_ = std::stoull(s, &used, 0);
      if (used != s.size() || s.front() == '-') throw std::invalid_argument(s);
    } catch (const std::exception&) {
      yaml::Fail(src, root["base_seed"], "base_seed",
                 fmt::format("expected an unsigned 64-bit integer, got '{}'", s));
    }
  }
  if (const YAML::Node j = root["jitter"]) {
    yaml::ExpectMap(src, j, "jitter", {"position_m", "arrival_s"});
    if (j["position_m"])
      sw->jitter_position_m_ = yaml::NonNegative(src, j["position_m"], "jitter.position_m");
    if (j["arrival_s"])
      sw->jitter_arrival_s_ = yaml::NonNegative(src, j["arrival_s"], "jitter.arrival_s");
  }
  if (root["jobs_switch_cost_s"]) {
    sw->jobs_switch_cost_s_ =
        yaml::NonNegative(src, root["jobs_switch_cost_s"], "jobs_switch_cost_s");
  }

  // The base scenario: loaded (and its behaviors learned) once for the whole sweep.
  const YAML::Node base_node = yaml::Required(src, root, "base", "base");
  const std::string base_file = yaml::String(src, base_node, "base");
  const std::filesystem::path base_path =
      std::filesystem::path(path).parent_path() / std::filesystem::path(base_file);
  if (!std::filesystem::is_regular_file(base_path)) {
    yaml::Fail(src, base_node, "base",
               fmt::format("base scenario '{}' not found", base_path.string()));
  }
  sw->base_ = LoadScenario(base_path.string());
  const YAML::Node base_yaml = yaml::LoadFile(base_path.string());
  sw->jobs_model_ = static_cast<bool>(base_yaml["jobs"]);
  const std::size_t nb = sw->base_.behaviors.size();

  // Task objects: what arrival patterns, jitter and instances apply to.
  if (const YAML::Node t = root["task_objects"]) {
    yaml::ExpectSequence(src, t, "task_objects");
    if (t.size() == 0) yaml::Fail(src, t, "task_objects", "expected at least one object id");
    std::set<std::size_t> seen;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string f = fmt::format("task_objects[{}]", i);
      const std::string id = yaml::String(src, t[i], f);
      std::size_t k = 0;
      while (k < sw->base_.objects.size() && sw->base_.objects[k].resource.id != id) ++k;
      if (k == sw->base_.objects.size())
        yaml::Fail(src, t[i], f, fmt::format("no object '{}' in the base scenario", id));
      if (!seen.insert(k).second) yaml::Fail(src, t[i], f, fmt::format("'{}' listed twice", id));
      sw->task_objects_.push_back(k);
    }
  } else {
    for (std::size_t k = 0; k < sw->base_.objects.size(); ++k) sw->task_objects_.push_back(k);
  }

  const YAML::Node axes = root["axes"] ? root["axes"] : YAML::Node(YAML::NodeType::Map);
  CheckAxisKeys(src, axes);
  // Scheduler x quantum: the quantum axis expands the schedulers with a time slice (rr) only.
  std::vector<std::string> scheds;
  if (const YAML::Node s = axes["scheduler"]) {
    if (s.IsScalar()) {
      scheds.push_back(yaml::String(src, s, "axes.scheduler"));
    } else {
      yaml::ExpectSequence(src, s, "axes.scheduler");
      for (std::size_t i = 0; i < s.size(); ++i)
        scheds.push_back(yaml::String(src, s[i], fmt::format("axes.scheduler[{}]", i)));
    }
    if (scheds.empty()) yaml::Fail(src, s, "axes.scheduler", "expected at least one scheduler");
    for (std::size_t i = 0; i < scheds.size(); ++i) {
      bool known = false;
      for (const char* n : kPolicyNames) known = known || scheds[i] == n;
      if (!known) {
        yaml::Fail(src, s.IsSequence() ? s[i] : s, fmt::format("axes.scheduler[{}]", i),
                   fmt::format("unknown scheduler '{}'; expected one of {}", scheds[i],
                               fmt::join(kPolicyNames, ", ")));
      }
    }
  } else {
    scheds.push_back(sw->base_.scheduler);
  }
  const bool any_rr = std::find(scheds.begin(), scheds.end(), "rr") != scheds.end();
  std::vector<double> quanta;
  if (const YAML::Node q = axes["quantum_s"]) {
    quanta = NumberAxis(src, q, "axes.quantum_s", true);
    if (!any_rr) {
      yaml::Fail(src, q, "axes.quantum_s",
                 "no scheduler of the sweep uses a time slice (only rr does)");
    }
  } else if (any_rr) {
    if (!(sw->base_.quantum_s > 0.0)) {
      yaml::Fail(src, axes["scheduler"], "axes.scheduler",
                 "rr needs axes.quantum_s or quantum_s in the base scenario");
    }
    quanta.push_back(sw->base_.quantum_s);
  }
  for (const auto& s : scheds) {
    if (s == "rr") {
      for (double q : quanta)
        sw->sched_.push_back({s, q, std::shared_ptr<const SchedulingPolicy>(MakePolicy(s, q))});
    } else {
      sw->sched_.push_back({s, 0.0, std::shared_ptr<const SchedulingPolicy>(MakePolicy(s))});
    }
  }

  // Priorities: explicit lists (one number per behavior) or every permutation of 1..n.
  if (const YAML::Node p = axes["priorities"]) {
    if (p.IsScalar()) {
      const std::string s = yaml::String(src, p, "axes.priorities");
      if (s != "permutations") {
        yaml::Fail(src, p, "axes.priorities",
                   fmt::format("expected permutations or a list of lists, got '{}'", s));
      }
      if (nb > 20) yaml::Fail(src, p, "axes.priorities", "more than 20 behaviors to permute");
      sw->permutations_ = true;
      sw->priorities_size_ = 1;
      for (std::size_t i = 2; i <= nb; ++i) sw->priorities_size_ *= i;
    } else {
      yaml::ExpectSequence(src, p, "axes.priorities");
      if (p.size() == 0)
        yaml::Fail(src, p, "axes.priorities", "expected at least one priority list");
      for (std::size_t i = 0; i < p.size(); ++i) {
        const std::string f = fmt::format("axes.priorities[{}]", i);
        yaml::ExpectSequence(src, p[i], f);
        if (p[i].size() != nb) {
          yaml::Fail(src, p[i], f,
                     fmt::format("expected {} priorities (one per behavior of the base), got {}",
                                 nb, p[i].size()));
        }
        std::vector<int> list;
        for (std::size_t b = 0; b < nb; ++b)
          list.push_back(yaml::Integer(src, p[i][b], fmt::format("{}[{}]", f, b)));
        sw->priority_lists_.push_back(list);
      }
      sw->priorities_size_ = sw->priority_lists_.size();
    }
  } else {
    std::vector<int> list;
    for (const auto& b : sw->base_.behaviors) list.push_back(b.priority);
    sw->priority_lists_.push_back(list);
  }

  if (const YAML::Node a = axes["arrival"]) {
    if (a.IsSequence()) {
      if (a.size() == 0) yaml::Fail(src, a, "axes.arrival", "expected at least one pattern");
      for (std::size_t i = 0; i < a.size(); ++i)
        sw->arrivals_.push_back(ReadArrival(src, a[i], fmt::format("axes.arrival[{}]", i)));
    } else {
      sw->arrivals_.push_back(ReadArrival(src, a, "axes.arrival"));
    }
  } else {
    sw->arrivals_.push_back(ArrivalPattern{});
  }
  sw->speeds_ = axes["speed_factor"]
                    ? NumberAxis(src, axes["speed_factor"], "axes.speed_factor", true)
                    : std::vector<double>{1.0};
  sw->switch_factors_ = axes["switch_cost_factor"] ? NumberAxis(src, axes["switch_cost_factor"],
                                                                "axes.switch_cost_factor", false)
                                                   : std::vector<double>{1.0};
  if (const YAML::Node n = axes["instances"]) {
    for (std::int64_t v : IntegerAxis(src, n, "axes.instances", 1, false)) {
      if (v > 1000) yaml::Fail(src, n, "axes.instances", "more than 1000 instances");
      sw->instances_.push_back(static_cast<int>(v));
    }
  } else {
    sw->instances_ = {1};
  }
  if (const YAML::Node n = axes["seeds"]) {
    for (std::int64_t v : IntegerAxis(src, n, "axes.seeds", 0, true))
      sw->seeds_.push_back(static_cast<std::uint64_t>(v));
  } else {
    sw->seeds_ = {0};
  }
  // Model options: an axis per option the file names, each value one of the accepted names.
  std::vector<const OptionAxis*> named;
  for (const OptionAxis& ax : OptionAxes()) {
    if (const YAML::Node n = axes[ax.name]) {
      sw->options_.push_back({&ax, ReadOptionAxis(src, n, ax)});
      named.push_back(&ax);
    }
  }
  sw->columns_ = ColumnsWith(named);
  sw->csv_header_ = CsvHeader(sw->columns_);

  // Jobs model: a faster robot finishes each job sooner (burst / speed factor).
  if (sw->jobs_model_) {
    for (double f : sw->speeds_) {
      YAML::Node copy = YAML::Clone(base_yaml);
      for (std::size_t i = 0; i < copy["jobs"].size(); ++i) {
        YAML::Node job = copy["jobs"][i];
        job["burst_s"] = fmt::format("{}", job["burst_s"].as<double>() / f);
      }
      YAML::Emitter e;
      e << copy;
      const Scenario scaled =
          ParseScenario(e.c_str(), base_path.string(), base_path.parent_path().string());
      std::vector<std::shared_ptr<const Behavior>> bs;
      for (const auto& b : scaled.behaviors) bs.push_back(b.behavior);
      sw->job_behaviors_.push_back(bs);
    }
  }

  std::uint64_t n = 1;
  std::vector<std::uint64_t> sizes = {
      sw->sched_.size(),          sw->priorities_size_,  sw->arrivals_.size(), sw->speeds_.size(),
      sw->switch_factors_.size(), sw->instances_.size(), sw->seeds_.size()};
  for (const auto& o : sw->options_) sizes.push_back(o.values.size());
  for (std::uint64_t s : sizes) {
    if (__builtin_mul_overflow(n, s, &n) || n > (1ULL << 62))
      yaml::Fail(src, axes, "axes", "the sweep has more than 2^62 points");
  }
  sw->size_ = n;
  return sw;
}

PointParams Sweep::Params(std::uint64_t index) const {
  PointParams p;
  p.index = index;
  std::uint64_t i = index;
  auto take = [&i](std::uint64_t n) {
    const std::uint64_t d = i % n;
    i /= n;
    return static_cast<std::size_t>(d);
  };
  // Seeds vary fastest, then instances, switch cost, speed, arrival, priorities, scheduler.
  p.seed = seeds_[take(seeds_.size())];
  p.instances = instances_[take(instances_.size())];
  p.switch_cost_factor = switch_factors_[take(switch_factors_.size())];
  p.speed_factor = speeds_[take(speeds_.size())];
  p.arrival = arrivals_[take(arrivals_.size())];
  const std::uint64_t pr = i % priorities_size_;
  i /= priorities_size_;
  p.priorities = permutations_ ? KthPermutation(base_.behaviors.size(), pr)
                               : priority_lists_[static_cast<std::size_t>(pr)];
  // Then the option axes, the first one fastest; the scheduler configuration is slowest.
  for (const auto& o : options_) p.options.push_back({o.axis, o.values[take(o.values.size())]});
  const SchedConfig& sc = sched_[take(sched_.size())];
  p.scheduler = sc.scheduler;
  p.quantum_s = sc.quantum_s;
  p.rng_seed = PointRngSeed(base_seed_, p.seed);
  return p;
}

void Sweep::Build(const PointParams& p, Episode& out) const {
  Scenario& sc = out.scenario;
  if (out.built_by != this) {
    sc = base_;
    out.built_by = this;
  } else {
    // Built from this sweep before: undo only what a point changes (the copies of the task
    // objects, their poses, the limits); the rest is set below for every point.
    sc.objects.resize(base_.objects.size());
    if (!jobs_model_ && jitter_position_m_ > 0.0) {
      for (std::size_t k : task_objects_)
        sc.objects[k].resource.pose.position = base_.objects[k].resource.pose.position;
    }
    sc.limits = base_.limits;
  }
  sc.scheduler = p.scheduler;
  sc.quantum_s = p.quantum_s;
  for (std::size_t b = 0; b < sc.behaviors.size(); ++b) sc.behaviors[b].priority = p.priorities[b];
  for (const OptionValue& o : p.options) o.axis->set(sc, o.value);
  if (jobs_model_) {
    const auto it = std::find(speeds_.begin(), speeds_.end(), p.speed_factor);
    const auto& bs = job_behaviors_[static_cast<std::size_t>(it - speeds_.begin())];
    for (std::size_t b = 0; b < sc.behaviors.size(); ++b) sc.behaviors[b].behavior = bs[b];
  } else {
    sc.limits.linear_speed_m_per_s *= p.speed_factor;
    sc.limits.angular_speed_rad_per_s *= p.speed_factor;
  }
  // Instances: copies 2..n of the task objects, appended in order, ids "<id>.<copy>".
  for (int c = 2; c <= p.instances; ++c) {
    for (std::size_t k : task_objects_) {
      ScenarioObject o = base_.objects[k];
      o.resource.id = fmt::format("{}.{}", o.resource.id, c);
      sc.objects.push_back(std::move(o));
    }
  }
  // Arrival pattern and jitter, in arrival order (copy-major), drawing from the point's seed.
  SplitMixRandom rng(p.rng_seed);
  const std::size_t nt = task_objects_.size();
  double t = 0.0;
  for (std::size_t k = 0; k < nt * static_cast<std::size_t>(p.instances); ++k) {
    const std::size_t copy = k / nt;
    ScenarioObject& o =
        copy == 0 ? sc.objects[task_objects_[k]] : sc.objects[base_.objects.size() + k - nt];
    switch (p.arrival.kind) {
      case ArrivalKind::kBase:
        t = base_.objects[task_objects_[k % nt]].arrival_s;
        break;
      case ArrivalKind::kStart:
        t = 0.0;
        break;
      case ArrivalKind::kEvery:
        t = static_cast<double>(k) * p.arrival.value;
        break;
      case ArrivalKind::kPoisson:
        t = k == 0 ? 0.0 : t + rng.Exponential(p.arrival.value);
        break;
    }
    o.arrival_s = t;
    if (jitter_arrival_s_ > 0.0) o.arrival_s += rng.Uniform(0.0, jitter_arrival_s_);
    if (!jobs_model_ && jitter_position_m_ > 0.0) {
      o.resource.pose.position.x() += rng.Uniform(-jitter_position_m_, jitter_position_m_);
      o.resource.pose.position.y() += rng.Uniform(-jitter_position_m_, jitter_position_m_);
    }
  }
  out.policy = nullptr;
  for (const auto& s : sched_) {
    if (s.scheduler == p.scheduler && s.quantum_s == p.quantum_s) out.policy = s.policy.get();
  }
  if (jobs_model_) {
    const double cost = jobs_switch_cost_s_ * p.switch_cost_factor;
    out.motion = cost > 0.0 ? std::make_unique<DispatchCostModel>(SimTime::Seconds(cost))
                            : std::unique_ptr<MotionModel>();
  } else if (p.switch_cost_factor == 1.0) {
    out.motion = std::make_unique<StraightLineMotionModel>(sc.limits);
  } else {
    out.motion = std::make_unique<ScaledMoveModel>(sc.limits, p.switch_cost_factor);
  }
}

RunResult Sweep::Run(std::uint64_t index, const SimOptions& options) const {
  Episode ep;
  Build(Params(index), ep);
  SimOptions opt = options;
  opt.motion = ep.motion.get();
  return Simulate(ep.scenario, *ep.policy, opt);
}

void AppendFixed6(std::string& out, double x) {
  // x = m 2^sh exactly; x 10^6 = m 10^6 2^sh, rounded to the nearest integer, ties to even
  // (what fmt and printf do with the exact binary value). 128-bit products keep it exact.
  if (!(x >= 0.0) || std::signbit(x) || x >= 9e12) {  // negative, NaN, huge: fmt itself
    fmt::format_to(std::back_inserter(out), "{:.6f}", x);
    return;
  }
  __extension__ typedef unsigned __int128 U128;
  int e = 0;
  const double f = std::frexp(x, &e);  // x = f 2^e, f in [0.5, 1) (or 0)
  const auto m = static_cast<std::uint64_t>(std::ldexp(f, 53));
  const int sh = e - 53;
  const U128 v = static_cast<U128>(m) * 1000000U;
  std::uint64_t q = 0;
  if (sh >= 0) {
    q = static_cast<std::uint64_t>(v << sh);  // x < 9e12: x 10^6 < 2^63
  } else if (-sh < 128) {
    const int s = -sh;
    U128 whole = v >> s;
    const U128 rest = v - (whole << s), half = static_cast<U128>(1) << (s - 1);
    if (rest > half || (rest == half && (whole & 1U) != 0)) ++whole;
    q = static_cast<std::uint64_t>(whole);
  }  // else x 10^6 < 2^-54: 0
  fmt::format_to(std::back_inserter(out), "{}.{:06d}", q / 1000000U, q % 1000000U);
}

std::string Sweep::Row(const PointParams& p, const RunResult& r) {
  std::string out;
  AppendRow(p, r, out);
  return out;
}

void Sweep::AppendRow(const PointParams& p, const RunResult& r, std::string& out) {
  // Written straight into `out` (no row object, no temporary strings): the same text as a
  // CsvWriter's, numbers as fmt's "{}", means with 6 decimals.
  double active = 0.0, pre = 0.0;
  SimTime max_flow = SimTime::Zero();
  for (const auto& m : r.processes) {
    active += m.active_total.seconds();
    pre += m.preemptions;
    max_flow = std::max(max_flow, m.flow());
  }
  const double n = r.processes.empty() ? 1.0 : static_cast<double>(r.processes.size());
  auto to = std::back_inserter(out);
  fmt::format_to(to, "{},", p.index);
  AppendCsvField(out, p.scheduler);
  out += ',';
  if (p.quantum_s > 0.0) fmt::format_to(to, "{}", p.quantum_s);
  out += ',';
  for (std::size_t i = 0; i < p.priorities.size(); ++i) {
    if (i > 0) out += ' ';
    fmt::format_to(to, "{}", p.priorities[i]);
  }
  out += ',';
  switch (p.arrival.kind) {
    case ArrivalKind::kBase:
    case ArrivalKind::kStart:
      out += p.arrival.Label();
      break;
    case ArrivalKind::kEvery:
      fmt::format_to(to, "every:{}", p.arrival.value);
      break;
    case ArrivalKind::kPoisson:
      fmt::format_to(to, "poisson:{}", p.arrival.value);
      break;
  }
  fmt::format_to(to, ",{},{},{},{}", p.speed_factor, p.switch_cost_factor, p.instances, p.seed);
  for (const OptionValue& o : p.options) {
    out += ',';
    AppendCsvField(out, o.value);
  }
  const auto seconds = [&out](SimTime t) {
    const std::int64_t ns = t.ns();
    if (ns < 0) {
      out += FormatSeconds(t);
    } else {
      fmt::format_to(std::back_inserter(out), "{}.{:09d}", ns / 1000000000, ns % 1000000000);
    }
  };
  fmt::format_to(to, ",{},{},", ToString(r.outcome), r.processes.size());
  seconds(r.total);
  fmt::format_to(to, ",{},", r.context_switches());
  seconds(r.task_motion);
  out += ',';
  seconds(r.switch_motion);
  fmt::format_to(to, ",{}", r.events);
  for (const double mean :
       {r.mean_flow_s(), r.mean_wait_s(), r.mean_ready_total_s(), active / n, pre / n}) {
    out += ',';
    AppendFixed6(out, mean);
  }
  out += ',';
  seconds(max_flow);
  out += '\n';
}

std::string Sweep::RunRow(std::uint64_t index) const {
  const PointParams p = Params(index);
  Episode ep;
  Build(p, ep);
  SimOptions opt;
  opt.motion = ep.motion.get();
  return Row(p, Simulate(ep.scenario, *ep.policy, opt));
}

LoadedPoint LoadPoint(const std::string& sweep_file, std::uint64_t index) {
  LoadedPoint lp;
  lp.sweep = Sweep::Load(sweep_file);
  if (index >= lp.sweep->size()) {
    throw InputError(sweep_file, 0, "--point",
                     fmt::format("point {} is beyond the sweep's {} points (0..{})", index,
                                 lp.sweep->size(), lp.sweep->size() - 1));
  }
  lp.params = lp.sweep->Params(index);
  lp.sweep->Build(lp.params, lp.episode);
  return lp;
}

}  // namespace robosched::sweep
