#include "robosched/calibrate/journal_fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include "ceres_quiet.hpp"
#include "robosched/drivers/fake_robot.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/realtime_robot.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::calibrate {
namespace {

// ---- the replay -----------------------------------------------------------------------------

/// The robot side of a replay past the journal's end: there is no robot.
class NoRobot final : public RobotDriver {
 public:
  std::string Describe() const override { return "journal replay (no robot)"; }
  RobotHello Connect(std::chrono::milliseconds) override { throw Gone(); }
  void Send(const RobotCommand&) override { throw Gone(); }
  std::optional<RobotEvent> Poll(std::chrono::milliseconds) override { throw Gone(); }
  void Close() noexcept override {}

 private:
  static DriverError Gone() {
    return DriverError(FaultKind::kDisconnect, "the journal ends here (no robot in a replay)");
  }
};

/// The executor's robot on the journal, keeping every command the coordinator begins.
class RecordingPort final : public RobotPort {
 public:
  explicit RecordingPort(RealTimeRobot& robot) : robot_(robot) {}
  bool wants_trajectories() const override { return true; }
  void Begin(const RobotCommand& command, SimTime now) override {
    commands.push_back(command);
    robot_.Begin(command, now);
  }
  TimedRobotEvent Halt(SimTime now) override { return robot_.Halt(now); }
  std::optional<TimedRobotEvent> Next(std::optional<SimTime> deadline) override {
    return robot_.Next(deadline);
  }
  std::vector<RobotCommand> commands;

 private:
  RealTimeRobot& robot_;
};

// ---- the model ------------------------------------------------------------------------------

constexpr std::array<MotionKind, 5> kKinds = {MotionKind::kTask, MotionKind::kConnect,
                                              MotionKind::kDeploy, MotionKind::kRegrasp,
                                              MotionKind::kRestore};
enum Slot { kLinear, kAngular, kGrasp, kRelease, kLatency, kSlots };
constexpr std::array<const char*, kSlots> kKeys = {
    "linear_speed_m_per_s", "angular_speed_rad_per_s", "grasp_s", "release_s", "latency_s"};
constexpr std::array<double, kSlots> kLower = {1e-3, 1e-3, 0.0, 0.0, -1.0};
constexpr std::array<double, kSlots> kUpper = {10.0, 100.0, 60.0, 60.0, 1.0};

std::size_t KindIndex(MotionKind k) {
  for (std::size_t i = 0; i < kKinds.size(); ++i) {
    if (kKinds[i] == k) return i;
  }
  return 0;  // kTransfer: a robot cannot tell it from a task
}

std::string SlotName(int slot) {
  return slot == kLatency ? std::string(kKeys[slot]) : fmt::format("robot.{}", kKeys[slot]);
}

/// A piece that takes time, reduced to what its duration depends on.
struct Piece {
  drivers::CommandPiece::Type type;
  std::size_t kind;
  double distance_m, angle_rad, commanded_s;
};

struct Observation {
  std::vector<Piece> pieces;
  double measured_s;
  /// 1 / the expected spread of the command's duration: the robot's noise is relative per
  /// piece, so sqrt(sum of the squared commanded piece times + kFloorS^2).
  double weight;
};

/// The spread of a command's duration that does not grow with its pieces (the wall clock's
/// and the link's jitter), seconds.
constexpr double kFloorS = 1.0;
/// Residuals more than this many robust standard deviations off are outliers.
constexpr double kOutlierSigmas = 5.0;

/// Which parameter each (kind, slot) uses: pooled (one per slot) or per kind.
struct Layout {
  bool per_kind = false;
  /// Parameter id of (kind, slot); latency: the same id for every kind.
  int Id(std::size_t kind, int slot) const {
    if (slot == kLatency) return per_kind ? static_cast<int>(kKinds.size()) * 4 : kLatency;
    return per_kind ? static_cast<int>(kind) * 4 + slot : slot;
  }
  int size() const { return per_kind ? static_cast<int>(kKinds.size()) * 4 + 1 : kSlots; }
  static int SlotOf(int id, bool per_kind) {
    return per_kind ? (id == 20 ? kLatency : id % 4) : id;
  }
  static std::size_t KindOf(int id) { return static_cast<std::size_t>(id / 4); }
};

/// Predicted seconds of `o` with parameters `x`; adds d(pred)/dx to `grad` (size x.size()).
double Predict(const Observation& o, const Layout& l, const std::vector<double>& x,
               std::vector<double>* grad) {
  using T = drivers::CommandPiece::Type;
  const int lat = l.Id(0, kLatency);
  double out = x[lat];
  if (grad) (*grad)[lat] += 1.0;
  for (const Piece& p : o.pieces) {
    switch (p.type) {
      case T::kHold:
        out += p.commanded_s;
        break;
      case T::kClose:
      case T::kOpen: {
        const int id = l.Id(p.kind, p.type == T::kClose ? kGrasp : kRelease);
        out += x[id];
        if (grad) (*grad)[id] += 1.0;
        break;
      }
      case T::kMove: {
        drivers::KindTiming t;
        const int lin = l.Id(p.kind, kLinear), ang = l.Id(p.kind, kAngular);
        t.linear_speed_m_per_s = x[lin];
        t.angular_speed_rad_per_s = x[ang];
        double dl = 0.0, da = 0.0;
        out += drivers::MoveSeconds(p.distance_m, p.angle_rad,
                                    kKinds[p.kind] == MotionKind::kTask ? p.commanded_s : 0.0, t,
                                    &dl, &da);
        if (grad) {
          (*grad)[lin] += dl;
          (*grad)[ang] += da;
        }
        break;
      }
    }
  }
  return out;
}

/// The ids an observation's prediction can depend on.
std::vector<int> Uses(const Observation& o, const Layout& l) {
  using T = drivers::CommandPiece::Type;
  std::vector<int> ids = {l.Id(0, kLatency)};
  for (const Piece& p : o.pieces) {
    if (p.type == T::kClose) ids.push_back(l.Id(p.kind, kGrasp));
    if (p.type == T::kOpen) ids.push_back(l.Id(p.kind, kRelease));
    if (p.type == T::kMove) {
      ids.push_back(l.Id(p.kind, kLinear));
      ids.push_back(l.Id(p.kind, kAngular));
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

/// Residual predicted - measured of one command over its fitted parameters.
class CommandCost final : public ceres::CostFunction {
 public:
  CommandCost(const Observation& o, const Layout& l, std::vector<int> ids,
              const std::vector<double>& fixed)
      : o_(o), l_(l), ids_(std::move(ids)), fixed_(fixed) {
    set_num_residuals(1);
    for (std::size_t i = 0; i < ids_.size(); ++i) mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    std::vector<double> x = fixed_;
    for (std::size_t i = 0; i < ids_.size(); ++i) x[ids_[i]] = parameters[i][0];
    std::vector<double> grad(x.size(), 0.0);
    const double w = o_.weight;
    residuals[0] = w * (Predict(o_, l_, x, jacobians ? &grad : nullptr) - o_.measured_s);
    if (jacobians) {
      for (std::size_t i = 0; i < ids_.size(); ++i) {
        if (jacobians[i]) jacobians[i][0] = w * grad[ids_[i]];
      }
    }
    return std::isfinite(residuals[0]);
  }

 private:
  const Observation& o_;
  const Layout& l_;
  std::vector<int> ids_;
  const std::vector<double>& fixed_;  ///< Values of the parameters not fitted.
};

struct Solution {
  std::vector<double> x, sigma;
  std::vector<bool> identified;
  std::vector<int> pieces;
  double cost = 0.0;
};

/// Fits the parameters `fitted` (by id) of layout `l`; `start` holds every parameter's
/// starting (and, not fitted, fixed) value.
Solution Fit(const std::vector<Observation>& obs, const Layout& l, const std::vector<double>& start,
             const std::vector<bool>& fitted, const std::vector<double>& factors) {
  const int n = l.size();
  const auto bound = [&](int id, bool upper) {
    const int slot = Layout::SlotOf(id, l.per_kind);
    return upper ? kUpper[slot] : kLower[slot];
  };
  // A problem over `x`, the ids in `vary` as parameter blocks (bounded); the others stay
  // in `x` as constants.
  const auto build = [&](std::vector<double>& x, const std::vector<bool>& vary,
                         ceres::Problem& problem) {
    for (const Observation& o : obs) {
      std::vector<int> ids;
      for (int id : Uses(o, l)) {
        if (vary[id]) ids.push_back(id);
      }
      if (ids.empty()) continue;
      std::vector<double*> blocks;
      for (int id : ids) blocks.push_back(&x[id]);
      problem.AddResidualBlock(new CommandCost(o, l, ids, x), nullptr, blocks);
      for (int id : ids) {
        problem.SetParameterLowerBound(&x[id], 0, bound(id, false));
        problem.SetParameterUpperBound(&x[id], 0, bound(id, true));
      }
    }
  };
  Solution best;
  best.cost = std::numeric_limits<double>::infinity();
  for (double f : factors) {
    std::vector<double> x = start;
    for (int id = 0; id < n; ++id) {
      if (!fitted[id]) continue;
      x[id] = Layout::SlotOf(id, l.per_kind) == kLatency
                  ? 0.0
                  : std::clamp(start[id] * f, bound(id, false), bound(id, true));
      if (Layout::SlotOf(id, l.per_kind) != kLatency && x[id] <= 0.0)
        x[id] = std::clamp(0.1 * f, bound(id, false), bound(id, true));  // a zero time
    }
    ceres::Problem problem;
    build(x, fitted, problem);
    if (problem.NumResidualBlocks() == 0) {
      best.x = x;
      best.cost = 0.0;
      break;
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 200;
    so.num_threads = 1;
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    so.gradient_tolerance = 1e-14;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (summary.final_cost < best.cost) {
      best.cost = summary.final_cost;
      best.x = x;
    }
  }
  // What the data constrain at the solution: some residual's derivative is not zero.
  best.identified.assign(n, false);
  best.pieces.assign(n, 0);
  best.sigma.assign(n, std::numeric_limits<double>::quiet_NaN());
  double ssr = 0.0;
  for (const Observation& o : obs) {
    std::vector<double> grad(n, 0.0);
    const double r = o.weight * (Predict(o, l, best.x, &grad) - o.measured_s);
    ssr += r * r;
    for (int id = 0; id < n; ++id) {
      if (grad[id] != 0.0) {
        best.identified[id] = fitted[id];
        ++best.pieces[id];
      }
    }
  }
  int p = 0;
  for (int id = 0; id < n; ++id) {
    if (fitted[id] && !best.identified[id]) best.x[id] = start[id];  // no data: unchanged
    p += best.identified[id] ? 1 : 0;
  }
  const int dof = static_cast<int>(obs.size()) - p;
  if (p == 0 || dof <= 0) return best;
  // Uncertainties: ceres::Covariance is (J'J)^-1 for unit residual variance; scaled by the
  // variance of the weighted residuals, SSR / (n - p).
  // Only identified parameters vary; the others are held where they are.
  std::vector<double> x = best.x;
  ceres::Problem problem;
  const std::vector<bool>& both = best.identified;
  build(x, both, problem);
  QuietCeres();
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (int id = 0; id < n; ++id) {
    if (both[id]) pairs.emplace_back(&x[id], &x[id]);
  }
  if (!cov.Compute(pairs, &problem)) return best;
  const double s2 = ssr / dof;
  for (int id = 0; id < n; ++id) {
    if (!both[id]) continue;
    double c = 0.0;
    if (cov.GetCovarianceBlock(&x[id], &x[id], &c) && c >= 0.0) best.sigma[id] = std::sqrt(c * s2);
  }
  return best;
}

double Rms(const std::vector<double>& r) {
  if (r.empty()) return 0.0;
  double s = 0.0;
  for (double v : r) s += v * v;
  return std::sqrt(s / static_cast<double>(r.size()));
}

}  // namespace

const char* ToString(JournalCommand::Status status) {
  switch (status) {
    case JournalCommand::Status::kUsed:
      return "used";
    case JournalCommand::Status::kStopped:
      return "stopped";
    case JournalCommand::Status::kFaulted:
      return "faulted";
    case JournalCommand::Status::kResent:
      return "resent";
    case JournalCommand::Status::kUnfinished:
      return "unfinished";
  }
  return "?";
}

std::vector<JournalCommand> ReplayJournal(const Scenario& scenario, const SchedulingPolicy& policy,
                                          const MotionModel* motion,
                                          const std::string& journal_path) {
  const JournalContents journal = ReadJournal(journal_path);
  if (journal.entries.empty())
    throw JournalError(
        fmt::format("{}: the journal has no entries (no command was sent)", journal_path));
  NoRobot none;
  RealTimeOptions ro;
  ro.reconnect_attempts = 0;
  ro.reconnect_delay = std::chrono::milliseconds(0);
  ro.connect_timeout = std::chrono::milliseconds(1);
  ro.answer_timeout = std::chrono::milliseconds(1);
  RealTimeRobot robot(none, ro, nullptr, journal.entries);
  RecordingPort port(robot);
  SimOptions so;
  so.motion = motion;
  try {
    RunEpisode(scenario, policy, port, so);
  } catch (const JournalError& e) {
    throw JournalError(fmt::format("{}: {}", journal_path, e.what()));
  }
  if (robot.replay_left() > 0) {
    throw JournalError(fmt::format(
        "{}: {} entries were not replayed: the run went differently from the journaled one "
        "(another scenario or other options?)",
        journal_path, robot.replay_left()));
  }
  // What the journal says of each command.
  struct Seen {
    std::size_t line = 0;
    int sent = 0;
    std::int64_t base_ns = 0;
    SimTime sent_at, done_at;
    bool done = false, stopped = false, fault = false;
  };
  std::map<std::uint64_t, Seen> seen;
  for (const JournalEntry& e : journal.entries) {
    using K = JournalEntry::Kind;
    if (e.kind == K::kSession || e.kind == K::kPerception) continue;
    Seen& s = seen[e.command];
    switch (e.kind) {
      case K::kSent:
        if (s.sent++ == 0) {
          s.line = e.line;
          s.sent_at = e.time;
          s.base_ns = e.base_ns;
        }
        break;
      case K::kDone:
        s.done = true;
        s.done_at = e.time;
        break;
      case K::kStopped:
        s.stopped = true;
        break;
      case K::kFault:
        s.fault = true;
        break;
      default:
        break;
    }
  }
  std::vector<JournalCommand> out;
  for (const RobotCommand& c : port.commands) {
    const auto it = seen.find(c.id);
    if (it == seen.end()) continue;  // begun after the journal's end
    const Seen& s = it->second;
    JournalCommand jc;
    jc.journal = journal_path;
    jc.line = s.line;
    jc.command = c;
    using S = JournalCommand::Status;
    jc.status = s.fault                        ? S::kFaulted
                : s.stopped                    ? S::kStopped
                : s.sent > 1 || s.base_ns != 0 ? S::kResent
                : !s.done                      ? S::kUnfinished
                                               : S::kUsed;
    if (jc.status == S::kUsed) jc.measured_s = (s.done_at - s.sent_at).seconds();
    out.push_back(std::move(jc));
  }
  return out;
}

const std::vector<std::string>& JournalFitParameters() {
  static const std::vector<std::string> names = {SlotName(kLinear), SlotName(kAngular),
                                                 SlotName(kGrasp), SlotName(kRelease),
                                                 SlotName(kLatency)};
  return names;
}

JournalFitResult FitJournalTiming(const std::vector<JournalCommand>& commands,
                                  const RobotLimits& limits, const JournalFitOptions& options) {
  std::array<bool, kSlots> fit{};
  if (options.fit.empty()) throw std::invalid_argument("--fit: no parameter given");
  for (const std::string& name : options.fit) {
    const auto& names = JournalFitParameters();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::string accepted;
      for (const auto& n : names) accepted += (accepted.empty() ? "" : ", ") + n;
      throw std::invalid_argument(fmt::format(
          "--fit: unknown parameter '{}' (journal fitting accepts {})", name, accepted));
    }
    fit[static_cast<std::size_t>(it - names.begin())] = true;
  }
  if (options.start_factors.empty()) throw std::invalid_argument("no start factor");
  JournalFitResult res;
  std::vector<Observation> obs;
  std::vector<const JournalCommand*> used;
  for (const JournalCommand& c : commands) {
    using S = JournalCommand::Status;
    switch (c.status) {
      case S::kUsed:
        break;
      case S::kStopped:
        ++res.stopped;
        continue;
      case S::kFaulted:
        ++res.faulted;
        continue;
      case S::kResent:
        ++res.resent;
        continue;
      case S::kUnfinished:
        ++res.unfinished;
        continue;
    }
    if (!(c.measured_s > 0.0)) {
      ++res.unfinished;  // done no later than sent: nothing to fit
      continue;
    }
    Observation o;
    o.measured_s = c.measured_s;
    double spread = kFloorS * kFloorS;
    for (const auto& p : drivers::CommandPieces(c.command)) {
      spread += std::pow(static_cast<double>(p.commanded_ns()) * 1e-9, 2.0);
      if (p.type == drivers::CommandPiece::Type::kMove && p.distance_m == 0.0 &&
          p.angle_rad == 0.0 && p.commanded_ns() == 0)
        continue;
      if (p.type == drivers::CommandPiece::Type::kHold && p.commanded_ns() == 0) continue;
      o.pieces.push_back({p.type, KindIndex(p.kind), p.distance_m, p.angle_rad,
                          static_cast<double>(p.commanded_ns()) * 1e-9});
    }
    o.weight = 1.0 / std::sqrt(spread);
    obs.push_back(std::move(o));
    used.push_back(&c);
  }
  res.used = static_cast<int>(obs.size());
  if (obs.empty()) {
    throw std::invalid_argument(fmt::format(
        "no usable command in the journals ({} stopped, {} faulted, {} resent, {} unfinished)",
        res.stopped, res.faulted, res.resent, res.unfinished));
  }
  const std::array<double, kSlots> scenario = {limits.linear_speed_m_per_s,
                                               limits.angular_speed_rad_per_s, limits.grasp_s,
                                               limits.release_s, 0.0};
  const auto run = [&](bool per_kind, std::vector<FittedParameter>& out,
                       std::vector<double>& predicted) {
    Layout l;
    l.per_kind = per_kind;
    std::vector<double> start(l.size());
    std::vector<bool> fitted(l.size());
    for (int id = 0; id < l.size(); ++id) {
      const int slot = Layout::SlotOf(id, per_kind);
      start[id] = scenario[slot];
      fitted[id] = fit[slot];
    }
    const Solution s = Fit(obs, l, start, fitted, options.start_factors);
    for (int id = 0; id < l.size(); ++id) {
      const int slot = Layout::SlotOf(id, per_kind);
      if (!fitted[id]) continue;
      if (per_kind && slot != kLatency && s.pieces[id] == 0) continue;  // no data of this kind
      FittedParameter f;
      const bool kinded = per_kind && slot != kLatency;
      f.kind = kinded ? MotionKindName(kKinds[Layout::KindOf(id)]) : "all";
      f.name = kinded ? fmt::format("{}.{}", f.kind, kKeys[slot]) : SlotName(slot);
      f.start = start[id];
      f.value = s.x[id];
      f.sigma = s.sigma[id];
      f.identified = s.identified[id] && std::isfinite(s.sigma[id]);
      f.lower = kLower[slot];
      f.upper = kUpper[slot];
      f.pieces = s.pieces[id];
      out.push_back(f);
    }
    predicted.clear();
    for (const Observation& o : obs) predicted.push_back(Predict(o, l, s.x, nullptr));
  };
  // Outliers (a wall-clock hiccup, a slow first command of a connection): weighted residuals
  // of the per-kind fit more than kOutlierSigmas robust standard deviations (1.4826 times the
  // median absolute deviation) from zero are left out, then both fits run on the rest.
  std::vector<FittedParameter> first;
  std::vector<double> kind_pred;
  run(true, first, kind_pred);
  std::vector<double> dev;
  for (std::size_t i = 0; i < obs.size(); ++i)
    dev.push_back(std::abs(obs[i].weight * (obs[i].measured_s - kind_pred[i])));
  std::vector<double> sorted = dev;
  std::sort(sorted.begin(), sorted.end());
  const double robust = 1.4826 * sorted[sorted.size() / 2];
  std::vector<const JournalCommand*> outliers;
  std::vector<double> outlier_measured;
  if (robust > 0.0) {
    std::size_t keep = 0;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (dev[i] > kOutlierSigmas * robust) {
        outliers.push_back(used[i]);
        continue;
      }
      obs[keep] = obs[i];
      used[keep] = used[i];
      ++keep;
    }
    obs.resize(keep);
    used.resize(keep);
  }
  res.outliers = static_cast<int>(outliers.size());
  res.used = static_cast<int>(obs.size());
  std::vector<double> pooled_pred;
  run(false, res.pooled, pooled_pred);
  run(true, res.per_kind, kind_pred);
  std::vector<double> rp, rk;
  std::array<std::vector<double>, kKinds.size()> by_kind;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    rp.push_back(obs[i].measured_s - pooled_pred[i]);
    rk.push_back(obs[i].measured_s - kind_pred[i]);
    CommandFit cf;
    cf.journal = used[i]->journal;
    cf.line = used[i]->line;
    cf.command = used[i]->command.id;
    cf.label = used[i]->command.label;
    cf.measured_s = obs[i].measured_s;
    cf.predicted_s = kind_pred[i];
    cf.residual_s = rk[i];
    std::array<bool, kKinds.size()> has{};
    for (const Piece& p : obs[i].pieces) {
      if (p.type != drivers::CommandPiece::Type::kHold) has[p.kind] = true;
    }
    for (std::size_t k = 0; k < kKinds.size(); ++k) {
      if (!has[k]) continue;
      cf.kinds.push_back(MotionKindName(kKinds[k]));
      by_kind[k].push_back(rk[i]);
    }
    res.commands.push_back(std::move(cf));
  }
  for (const JournalCommand* c : outliers) {
    CommandFit cf;
    cf.journal = c->journal;
    cf.line = c->line;
    cf.command = c->command.id;
    cf.label = c->command.label;
    cf.measured_s = c->measured_s;
    cf.outlier = true;
    res.commands.push_back(std::move(cf));
  }
  res.rms_pooled_s = Rms(rp);
  res.rms_per_kind_s = Rms(rk);
  for (std::size_t k = 0; k < kKinds.size(); ++k) {
    if (by_kind[k].empty()) continue;
    KindFit kf;
    kf.kind = MotionKindName(kKinds[k]);
    kf.commands = static_cast<int>(by_kind[k].size());
    kf.rms_s = Rms(by_kind[k]);
    for (double r : by_kind[k]) kf.max_abs_s = std::max(kf.max_abs_s, std::abs(r));
    res.kinds.push_back(kf);
  }
  res.fitted = limits;
  for (const FittedParameter& f : res.pooled) {
    if (!f.identified) continue;
    if (f.name == SlotName(kLinear)) res.fitted.linear_speed_m_per_s = f.value;
    if (f.name == SlotName(kAngular)) res.fitted.angular_speed_rad_per_s = f.value;
    if (f.name == SlotName(kGrasp)) res.fitted.grasp_s = f.value;
    if (f.name == SlotName(kRelease)) res.fitted.release_s = f.value;
  }
  return res;
}

}  // namespace robosched::calibrate
