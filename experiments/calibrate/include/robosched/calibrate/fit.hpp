#pragma once
/// @file fit.hpp
/// Fitting scenario parameters to measurements (docs/calibration.md): residuals from sources
/// (measured whole runs; others can be added), a bounded least-squares fit with central numeric
/// differences, a deterministic multi-start and the uncertainties of the fitted values.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robosched/calibrate/measured.hpp"
#include "robosched/calibrate/parameters.hpp"
#include "robosched/sim/scenario.hpp"

namespace robosched::calibrate {

/// One measured cell beside its simulation.
struct Cell {
  std::string label;  ///< "setting 1 rr(20) total_s".
  double measured = 0;
  double simulated = 0;
  double residual = 0;  ///< What the fit minimises (weighted).
  bool timing = true;   ///< A time (in the median); false: a count (switches).
  /// sim / measured - 1 (for counts: (sim - measured) / max(measured, 1)).
  double Deviation() const;
};

/// A source of residuals: the scenarios with trial parameter values in, residuals out.
class ResidualSource {
 public:
  virtual ~ResidualSource() = default;
  /// Residuals this source gives (fixed).
  virtual std::size_t size() const = 0;
  /// Writes size() residuals for `scenarios` to `out`; appends its cells to `cells` when given.
  virtual void Evaluate(const std::vector<Scenario>& scenarios, double* out,
                        std::vector<Cell>* cells) const = 0;
};

/// Residuals from measured whole runs: sim / measured - 1 for every measured time; for a
/// switch count `switch_weight` * (sim - measured) / max(measured, 1). A run that does not
/// complete gives kIncompleteResidual for each of its cells.
class MeasuredRunsSource final : public ResidualSource {
 public:
  static constexpr double kIncompleteResidual = 10.0;
  /// Throws InputError when a run's setting is not one of the `scenario_count` scenarios.
  MeasuredRunsSource(MeasuredRuns runs, std::size_t scenario_count, double switch_weight);
  std::size_t size() const override { return size_; }
  void Evaluate(const std::vector<Scenario>& scenarios, double* out,
                std::vector<Cell>* cells) const override;

 private:
  MeasuredRuns runs_;
  double switch_weight_;
  std::size_t size_ = 0;
};

struct FitOptions {
  /// Relative step of the central differences: each parameter is moved by this fraction of its
  /// value, large enough to step over the small jumps of the simulated cost.
  double relative_step = 0.05;
  int starts = 8;           ///< Multi-start points: the starting values, then a Latin hypercube.
  std::uint64_t seed = 1;   ///< Seed of the Latin hypercube (robosched::Random).
  int max_iterations = 50;  ///< Per start.
  /// 0: plain least squares. > 0: the Cauchy loss rho(s) = b log(1 + s / b), b = scale^2, on
  /// every squared residual s: cells deviating by much more than `loss_scale` weigh less, so a
  /// few cells the model cannot match do not pull the others away.
  double loss_scale = 0.0;
  /// Called after each start with its number (1-based), the starts and its final cost.
  std::function<void(int start, int starts, double cost)> on_start;
};

struct FittedParameter {
  std::string name, unit;
  double start = 0, value = 0, lower = 0, upper = 0;
  std::optional<double> sigma;  ///< One standard deviation; nullopt when rank-deficient.
};

struct FitResult {
  std::vector<FittedParameter> parameters;
  std::vector<Scenario> scenarios;  ///< The scenarios with the fitted values.
  std::vector<Cell> cells;          ///< At the fitted values, in source order.
  double cost = 0;     ///< 1/2 sum of rho(squared residual) (rho(s) = s without a loss).
  int best_start = 0;  ///< 1-based.
  int starts = 0;
  /// Median and worst |deviation| over the timing cells; worst = index into cells.
  double median_abs_deviation = 0;
  std::optional<std::size_t> worst;
};

/// Fits `parameters` (shared by all scenarios) to the residuals of `sources`. Deterministic:
/// the same inputs give the same result bit for bit.
FitResult Fit(const std::vector<Scenario>& scenarios, const std::vector<Parameter>& parameters,
              const std::vector<const ResidualSource*>& sources, const FitOptions& options);

/// Median and worst |deviation| of the timing cells (worst: index; nullopt without one).
std::pair<double, std::optional<std::size_t>> SummarizeCells(const std::vector<Cell>& cells);

}  // namespace robosched::calibrate
