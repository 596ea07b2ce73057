#pragma once
/// @file sweep.hpp
/// Parameter sweeps: a base scenario plus axes (scheduler, quantum, priorities, arrival
/// pattern, robot speed, switch-cost factor, instances, seeds, and the scenario's model options
/// such as preempt_at). Every point's parameters and
/// random seed follow from its index alone, so any point can be rerun by itself. The file
/// format and the randomization are documented in docs/sweeps.md.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/motion_model.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::sweep {

/// The random seed of a point: DeriveSeed(base_seed, seed) (robosched/common/random.hpp), i.e.
/// splitmix64(splitmix64(base_seed) ^ seed), where `seed` is the value on the point's seeds
/// axis (points that share a seed share their randomization). A point draws its numbers from
/// SplitMixRandom(PointRngSeed(...)).
std::uint64_t PointRngSeed(std::uint64_t base_seed, std::uint64_t seed);

/// How the task objects arrive.
enum class ArrivalKind { kBase, kStart, kEvery, kPoisson };

/// An arrival pattern: as in the base scenario, all at t = 0, one every `value` seconds, or
/// a Poisson process of rate `value` per second.
struct ArrivalPattern {
  ArrivalKind kind = ArrivalKind::kBase;
  double value = 0.0;
  /// "base", "start", "every:20", "poisson:0.05".
  std::string Label() const;
};

/// A scenario option with a fixed set of named values (an enum such as `preempt_at`), swept by
/// the axis `axes.<name>: [value, ...]`. A sweep that names the axis gets a results column of the
/// same name (after `seed`); one that does not keeps the base scenario's value and its rows keep
/// the columns of Columns(). Adding an option to sweeps is one entry of OptionAxes().
struct OptionAxis {
  const char* name;                          ///< Axis key, scenario key and column name.
  std::vector<std::string_view> accepted;    ///< The value names, as scenario files spell them.
  void (*set)(Scenario&, std::string_view);  ///< Sets the option (the name is accepted).
  const char* (*get)(const Scenario&);       ///< The option's name in a scenario.
};

/// Every option a sweep can vary, in column (and point-index) order.
const std::vector<OptionAxis>& OptionAxes();

/// The value of one option axis at a point.
struct OptionValue {
  const OptionAxis* axis = nullptr;
  std::string_view value;  ///< One of axis->accepted.
};

/// The parameters of one point, derived from its index.
struct PointParams {
  std::uint64_t index = 0;
  std::string scheduler;
  double quantum_s = 0.0;       ///< 0 for schedulers without a time slice.
  std::vector<int> priorities;  ///< One per behavior, in the base scenario's order.
  ArrivalPattern arrival;
  double speed_factor = 1.0;
  double switch_cost_factor = 1.0;
  int instances = 1;
  std::uint64_t seed = 0;      ///< Value on the seeds axis.
  std::uint64_t rng_seed = 0;  ///< PointRngSeed(base_seed, seed).
  /// The option axes the sweep names (in OptionAxes() order) and their values; empty when it
  /// names none.
  std::vector<OptionValue> options;
};

/// One column of the results.
struct Column {
  const char* name;
  const char* sql_type;  ///< INTEGER, REAL or TEXT.
  bool parameter;        ///< A sweep parameter (indexed in SQLite) rather than a metric.
};

/// The columns of a results row of a sweep that names no option axis, in order: parameters,
/// run metrics, per-process means.
const std::vector<Column>& Columns();
/// The columns with those of `options` (OptionAxes() entries, in that order) after `seed`.
std::vector<Column> ColumnsWith(const std::vector<const OptionAxis*>& options);
/// The columns a results header names: Columns() with any option columns after `seed`, in
/// OptionAxes() order; empty if `header` is not the header of sweep results.
std::vector<Column> ColumnsOfHeader(const std::vector<std::string>& header);
/// The CSV header line (with its newline) of `columns` (default: Columns()).
std::string CsvHeader();
std::string CsvHeader(const std::vector<Column>& columns);

/// Appends `x` with 6 fixed decimals, the same text as fmt's "{:.6f}" (the per-process means
/// of a row), without fmt's general fixed-precision path for the usual values (0 <= x < 9e12).
void AppendFixed6(std::string& out, double x);

/// A prepared episode: the point's scenario, policy and motion model.
struct Episode {
  Scenario scenario;
  const SchedulingPolicy* policy = nullptr;
  std::unique_ptr<MotionModel> motion;
  /// The sweep that built `scenario` last (Build then resets only what a point changes).
  const void* built_by = nullptr;
};

/// A loaded sweep. Immutable after Load; every method is const and thread-safe.
class Sweep {
 public:
  /// Reads and validates a sweep file and loads (learns) its base scenario once. Throws
  /// InputError ("FILE:LINE: field 'F': ...") for bad input.
  static std::shared_ptr<const Sweep> Load(const std::string& path);

  const std::string& name() const { return name_; }
  /// Sweep identity: name and a 64-bit FNV-1a hash of the sweep file, "NAME-HEX".
  const std::string& id() const { return id_; }
  const std::string& source() const { return source_; }
  /// The sweep file's text (stored with SQLite results for provenance).
  const std::string& text() const { return text_; }
  const Scenario& base() const { return base_; }
  /// True for an abstract-jobs base (docs/scenario-format.md, "Abstract jobs").
  bool jobs_model() const { return jobs_model_; }
  /// Number of points (the product of the axis sizes).
  std::uint64_t size() const { return size_; }
  /// The columns of this sweep's rows: Columns() plus one per option axis it names.
  const std::vector<Column>& columns() const { return columns_; }
  /// The CSV header of this sweep's results (with its newline).
  const std::string& csv_header() const { return csv_header_; }

  /// The parameters of point `index` (< size()).
  PointParams Params(std::uint64_t index) const;
  /// Builds point `index`'s episode into `out` (reusing its storage).
  void Build(const PointParams& p, Episode& out) const;
  /// Simulates point `index`.
  RunResult Run(std::uint64_t index, const SimOptions& options = {}) const;
  /// The CSV row of a point (fields in the order of its sweep's columns(), with its newline).
  static std::string Row(const PointParams& p, const RunResult& r);
  /// The same, appended to `out`.
  static void AppendRow(const PointParams& p, const RunResult& r, std::string& out);
  /// Params + Build + Simulate + Row.
  std::string RunRow(std::uint64_t index) const;

 private:
  struct SchedConfig {
    std::string scheduler;
    double quantum_s = 0.0;
    std::shared_ptr<const SchedulingPolicy> policy;
  };
  std::string name_, id_, source_, text_;
  Scenario base_;
  bool jobs_model_ = false;
  std::uint64_t base_seed_ = 0;
  double jitter_position_m_ = 0.0;
  double jitter_arrival_s_ = 0.0;
  double jobs_switch_cost_s_ = 0.0;
  std::vector<std::size_t> task_objects_;  ///< Indices into base_.objects, in arrival order.
  std::vector<SchedConfig> sched_;
  bool permutations_ = false;
  std::vector<std::vector<int>> priority_lists_;
  std::uint64_t priorities_size_ = 1;
  std::vector<ArrivalPattern> arrivals_;
  std::vector<double> speeds_;
  /// Jobs model: the job behaviors with bursts divided by each speed factor.
  std::vector<std::vector<std::shared_ptr<const Behavior>>> job_behaviors_;
  std::vector<double> switch_factors_;
  std::vector<int> instances_;
  std::vector<std::uint64_t> seeds_;
  /// The option axes named by the sweep file, in OptionAxes() order.
  struct OptionValues {
    const OptionAxis* axis;
    std::vector<std::string_view> values;
  };
  std::vector<OptionValues> options_;
  std::vector<Column> columns_;
  std::string csv_header_;
  std::uint64_t size_ = 0;
};

/// One point of a sweep file, ready to simulate (`robosched run --from-sweep F --point N`).
struct LoadedPoint {
  std::shared_ptr<const Sweep> sweep;
  PointParams params;
  Episode episode;
};

/// Loads `sweep_file` and builds point `index`; throws InputError if there is no such point.
LoadedPoint LoadPoint(const std::string& sweep_file, std::uint64_t index);

}  // namespace robosched::sweep
