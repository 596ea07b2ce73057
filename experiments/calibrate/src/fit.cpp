#include "robosched/calibrate/fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ceres_quiet.hpp"
#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/common/random.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::calibrate {

double Cell::Deviation() const {
  if (timing) return simulated / measured - 1.0;
  return (simulated - measured) / std::max(measured, 1.0);
}

std::pair<double, std::optional<std::size_t>> SummarizeCells(const std::vector<Cell>& cells) {
  std::vector<double> devs;
  std::optional<std::size_t> worst;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!cells[i].timing) continue;
    const double d = std::abs(cells[i].Deviation());
    devs.push_back(d);
    if (!worst || d > std::abs(cells[*worst].Deviation())) worst = i;
  }
  if (devs.empty()) return {0.0, std::nullopt};
  std::sort(devs.begin(), devs.end());
  const std::size_t n = devs.size();
  const double median = n % 2 == 1 ? devs[n / 2] : 0.5 * (devs[n / 2 - 1] + devs[n / 2]);
  return {median, worst};
}

// ---- measured whole runs --------------------------------------------------------------------

MeasuredRunsSource::MeasuredRunsSource(MeasuredRuns runs, std::size_t scenario_count,
                                       double switch_weight)
    : runs_(std::move(runs)), switch_weight_(switch_weight) {
  for (const MeasuredRun& r : runs_.runs) {
    if (static_cast<std::size_t>(r.setting) > scenario_count)
      throw InputError(
          runs_.source, r.line, "setting",
          fmt::format("expected a setting from 1 to {} (one per scenario given), got {}",
                      scenario_count, r.setting));
    for (const auto& v : r.values) size_ += v.has_value() ? 1 : 0;
  }
}

void MeasuredRunsSource::Evaluate(const std::vector<Scenario>& scenarios, double* out,
                                  std::vector<Cell>* cells) const {
  std::size_t k = 0;
  for (const MeasuredRun& run : runs_.runs) {
    const auto policy = MakePolicy(run.scheduler, run.quantum_s);
    const RunResult r = Simulate(scenarios[static_cast<std::size_t>(run.setting - 1)], *policy);
    const bool complete = r.outcome == RunOutcome::kCompleted;
    const double n = static_cast<double>(r.processes.size());
    for (const Metric m : kMetrics) {
      const auto& measured = run.values[static_cast<std::size_t>(m)];
      if (!measured) continue;
      Cell c;
      c.label = fmt::format("{} {}", run.Label(), ColumnName(m));
      c.measured = *measured;
      c.timing = m != Metric::kSwitches;
      switch (m) {
        case Metric::kTotal:
          c.simulated = r.total.seconds();
          break;
        case Metric::kWait:
          c.simulated = r.mean_wait_s();
          break;
        case Metric::kPerProcess:
          c.simulated = n > 0 ? r.total.seconds() / n : 0.0;
          break;
        case Metric::kSwitches:
          c.simulated = r.context_switches();
          break;
      }
      c.residual = !complete  ? kIncompleteResidual
                   : c.timing ? c.Deviation()
                              : switch_weight_ * c.Deviation();
      out[k++] = c.residual;
      if (cells) cells->push_back(std::move(c));
    }
  }
}

// ---- the fit --------------------------------------------------------------------------------

namespace {

/// The scenarios and residual sources at parameter vectors.
class Model {
 public:
  Model(const std::vector<Scenario>& scenarios, const std::vector<Parameter>& parameters,
        const std::vector<const ResidualSource*>& sources)
      : scenarios_(scenarios), parameters_(parameters), sources_(sources) {
    for (const ResidualSource* s : sources_) residuals_ += s->size();
  }
  std::size_t residuals() const { return residuals_; }
  /// The scenarios at `x` (each value clamped into its bounds: the differences step past them).
  std::vector<Scenario> At(const double* x) const {
    std::vector<Scenario> out = scenarios_;
    for (std::size_t i = 0; i < parameters_.size(); ++i) {
      const Parameter& p = parameters_[i];
      const double v = std::clamp(x[i], p.lower, p.upper);
      for (Scenario& s : out) p.Set(s, v);
    }
    return out;
  }
  void Evaluate(const double* x, double* out, std::vector<Cell>* cells) const {
    const std::vector<Scenario> at = At(x);
    std::size_t k = 0;
    for (const ResidualSource* s : sources_) {
      s->Evaluate(at, out + k, cells);
      k += s->size();
    }
  }

 private:
  const std::vector<Scenario>& scenarios_;
  const std::vector<Parameter>& parameters_;
  const std::vector<const ResidualSource*>& sources_;
  std::size_t residuals_ = 0;
};

struct Residuals {
  const Model* model;
  bool operator()(double const* const* x, double* out) const {
    model->Evaluate(x[0], out, nullptr);
    return true;
  }
};

using CostFunction = ceres::DynamicNumericDiffCostFunction<Residuals, ceres::CENTRAL>;

/// A problem over `x` (bounded) with the model's residuals.
void SetUp(ceres::Problem& problem, const Model& model, const std::vector<Parameter>& parameters,
           double relative_step, double loss_scale, std::vector<double>& x) {
  ceres::NumericDiffOptions diff;
  diff.relative_step_size = relative_step;
  auto* cost = new CostFunction(new Residuals{&model}, ceres::TAKE_OWNERSHIP, diff);
  cost->AddParameterBlock(static_cast<int>(x.size()));
  cost->SetNumResiduals(static_cast<int>(model.residuals()));
  problem.AddResidualBlock(cost, loss_scale > 0 ? new ceres::CauchyLoss(loss_scale) : nullptr,
                           x.data());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    problem.SetParameterLowerBound(x.data(), static_cast<int>(i), parameters[i].lower);
    problem.SetParameterUpperBound(x.data(), static_cast<int>(i), parameters[i].upper);
  }
}

/// The starting points: the scenario's values (clamped), then a Latin hypercube of the bounds
/// (log-uniform for log_spread parameters) from `seed`.
std::vector<std::vector<double>> StartPoints(const std::vector<Parameter>& parameters, int starts,
                                             std::uint64_t seed) {
  const std::size_t k = parameters.size();
  std::vector<std::vector<double>> points(static_cast<std::size_t>(std::max(starts, 1)),
                                          std::vector<double>(k));
  for (std::size_t i = 0; i < k; ++i)
    points[0][i] = std::clamp(parameters[i].start, parameters[i].lower, parameters[i].upper);
  const int n = static_cast<int>(points.size()) - 1;
  if (n == 0) return points;
  Random rng(seed);
  for (std::size_t i = 0; i < k; ++i) {
    std::vector<int> strata(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) strata[static_cast<std::size_t>(j)] = j;
    for (int j = n - 1; j > 0; --j)
      std::swap(strata[static_cast<std::size_t>(j)],
                strata[static_cast<std::size_t>(rng.UniformInt(0, j))]);
    const Parameter& p = parameters[i];
    const bool log = p.info->log_spread && p.lower > 0;
    const double lo = log ? std::log(p.lower) : p.lower, hi = log ? std::log(p.upper) : p.upper;
    for (int j = 0; j < n; ++j) {
      const double u = (strata[static_cast<std::size_t>(j)] + rng.Uniform01()) / n;
      const double v = lo + (hi - lo) * u;
      points[static_cast<std::size_t>(j) + 1][i] =
          std::clamp(log ? std::exp(v) : v, p.lower, p.upper);
    }
  }
  return points;
}

/// 1/2 sum of rho(r^2) at `x` (the Cauchy loss of `loss_scale`, or none).
double Cost(const Model& model, const std::vector<double>& x, double loss_scale) {
  std::vector<double> r(model.residuals());
  model.Evaluate(x.data(), r.data(), nullptr);
  const double b = loss_scale * loss_scale;
  double cost = 0;
  for (const double v : r) cost += 0.5 * (loss_scale > 0 ? b * std::log1p(v * v / b) : v * v);
  return cost;
}

}  // namespace

FitResult Fit(const std::vector<Scenario>& scenarios, const std::vector<Parameter>& parameters,
              const std::vector<const ResidualSource*>& sources, const FitOptions& options) {
  const Model model(scenarios, parameters, sources);
  FitResult result;
  const auto points = StartPoints(parameters, options.starts, options.seed);
  result.starts = static_cast<int>(points.size());
  std::vector<double> best;
  double best_cost = 0;
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.num_threads = 1;
  solver.max_num_iterations = options.max_iterations;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  // Tight: a start ends by the iteration limit or a step that changes nothing, not because the
  // cost fell by a small fraction (close to the optimum of exact data it falls slowly).
  solver.function_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-12;
  for (std::size_t s = 0; s < points.size(); ++s) {
    std::vector<double> x = points[s];
    if (!parameters.empty()) {
      ceres::Problem problem;
      SetUp(problem, model, parameters, options.relative_step, options.loss_scale, x);
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
    }
    const double cost = Cost(model, x, options.loss_scale);
    if (best.empty() || cost < best_cost) {
      best = x;
      best_cost = cost;
      result.best_start = static_cast<int>(s) + 1;
    }
    if (options.on_start) options.on_start(static_cast<int>(s) + 1, result.starts, cost);
  }
  for (std::size_t i = 0; i < parameters.size(); ++i)
    best[i] = std::clamp(best[i], parameters[i].lower, parameters[i].upper);
  result.cost = best_cost;
  result.scenarios = model.At(best.data());
  std::vector<double> r(model.residuals());
  model.Evaluate(best.data(), r.data(), &result.cells);
  std::tie(result.median_abs_deviation, result.worst) = SummarizeCells(result.cells);

  // Uncertainties: (J^T J)^-1 scaled by the residual variance 2 cost / (m - k); none when J is
  // rank-deficient or there are no more residuals than parameters.
  std::vector<std::optional<double>> sigma(parameters.size());
  const std::size_t m = model.residuals(), k = parameters.size();
  QuietCeres();
  if (k > 0 && m > k) {
    std::vector<double> x = best;
    ceres::Problem problem;
    SetUp(problem, model, parameters, options.relative_step, options.loss_scale, x);
    // A parameter that ended on a bound is held there: its direction says nothing about the
    // others' spread (and would make J^T J singular when the cost is flat past the bound).
    std::vector<int> held;
    for (std::size_t i = 0; i < k; ++i) {
      const double span = parameters[i].upper - parameters[i].lower;
      if (best[i] <= parameters[i].lower + 1e-9 * span ||
          best[i] >= parameters[i].upper - 1e-9 * span)
        held.push_back(static_cast<int>(i));
    }
    if (!held.empty() && held.size() < k)
      problem.SetManifold(x.data(), new ceres::SubsetManifold(static_cast<int>(k), held));
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    copt.null_space_rank = 0;
    copt.num_threads = 1;
    copt.apply_loss_function = options.loss_scale > 0;
    ceres::Covariance covariance(copt);
    const std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
    if (covariance.Compute(blocks, &problem)) {
      std::vector<double> c(k * k);
      covariance.GetCovarianceBlock(x.data(), x.data(), c.data());
      const double variance = 2.0 * best_cost / static_cast<double>(m - k);
      for (std::size_t i = 0; i < k; ++i) {
        const double v = c[i * k + i] * variance;
        const bool at_bound =
            std::find(held.begin(), held.end(), static_cast<int>(i)) != held.end();
        if (!at_bound && std::isfinite(v) && v >= 0) sigma[i] = std::sqrt(v);
      }
    }
  }
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const Parameter& p = parameters[i];
    result.parameters.push_back(
        {p.name, p.info->unit, p.start, best[i], p.lower, p.upper, sigma[i]});
  }
  return result;
}

}  // namespace robosched::calibrate
