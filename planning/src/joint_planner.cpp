#include "robosched/planning/joint_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>

namespace robosched::planning {
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace {

/// Serializes all OMPL use in the process (its seed generator is global).
std::mutex& OmplMutex() {
  static std::mutex mutex;
  return mutex;
}

void InitializeOmplOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(1);
  });
}

Eigen::VectorXd ToVector(const ob::State* state, int dof) {
  const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  return Eigen::Map<const Eigen::VectorXd>(s->values, dof);
}

void FromVector(const Eigen::VectorXd& q, ob::State* state) {
  auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  for (Eigen::Index i = 0; i < q.size(); ++i) s->values[i] = q[i];
}

/// Exact-geometry state check.
class SceneValidityChecker final : public ob::StateValidityChecker {
 public:
  SceneValidityChecker(const ob::SpaceInformationPtr& si, const CollisionScene& scene)
      : ob::StateValidityChecker(si), scene_(scene), dof_(scene.robot().dof()) {}
  bool isValid(const ob::State* state) const override {
    return si_->satisfiesBounds(state) && !scene_.InCollision(ToVector(state, dof_));
  }

 private:
  const CollisionScene& scene_;
  int dof_;
};

/// Answers of CollisionScene::CheckMotion during one plan, by the exact bits of both ends.
/// The check is a deterministic function of (scene, q0, q1), so a repeated query (the
/// simplifier retries the same vertex pairs; the final path check repeats the planner's and
/// simplifier's edges) takes the stored answer: the same result as recomputing it. A free
/// answer holds for the whole straight segment, so it also answers the reversed segment.
class MotionMemo {
 public:
  struct Answer {
    bool collision = false;
    double last_free_fraction = 1.0;
  };
  explicit MotionMemo(const CollisionScene& scene) : scene_(scene) {}

  Answer Check(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    std::vector<double> key = Key(a, b);
    if (const auto it = answers_.find(key); it != answers_.end()) return it->second;
    if (const auto it = answers_.find(Key(b, a)); it != answers_.end() && !it->second.collision) {
      return it->second;
    }
    const MotionReport r = scene_.CheckMotion(a, b);
    const Answer answer{r.collision, r.collision ? r.last_free_fraction : 1.0};
    answers_.emplace(std::move(key), answer);
    return answer;
  }

 private:
  static std::vector<double> Key(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    std::vector<double> key(a.data(), a.data() + a.size());
    key.insert(key.end(), b.data(), b.data() + b.size());
    return key;
  }
  const CollisionScene& scene_;
  std::map<std::vector<double>, Answer> answers_;  // No NaNs in valid states: a strict order.
};

/// CollisionScene::CheckMotion: continuous, the same check the final path gets.
class SceneMotionValidator final : public ob::MotionValidator {
 public:
  SceneMotionValidator(const ob::SpaceInformationPtr& si, const CollisionScene& scene,
                       MotionMemo* memo)
      : ob::MotionValidator(si), dof_(scene.robot().dof()), memo_(memo) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = !memo_->Check(ToVector(s1, dof_), ToVector(s2, dof_)).collision;
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const MotionMemo::Answer r = memo_->Check(ToVector(s1, dof_), ToVector(s2, dof_));
    if (!r.collision) {
      valid_++;
      return true;
    }
    invalid_++;
    last_valid.second = r.last_free_fraction;
    if (last_valid.first != nullptr) {
      si_->getStateSpace()->interpolate(s1, s2, r.last_free_fraction, last_valid.first);
    }
    return false;
  }

 private:
  int dof_;
  MotionMemo* memo_;
};

/// PRM whose solve() runs in the calling thread (OMPL's PRM::solve starts a second thread
/// that evaluates the termination condition concurrently, which breaks determinism).
class SerialPrm final : public og::PRM {
 public:
  explicit SerialPrm(const ob::SpaceInformationPtr& si) : og::PRM(si) { setName("PRM"); }

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    checkValidity();
    while (const ob::State* st = pis_.nextStart()) {
      startM_.push_back(addMilestone(si_->cloneState(st)));
    }
    while (const ob::State* st = pis_.nextGoal()) {
      goalM_.push_back(addMilestone(si_->cloneState(st)));
    }
    if (startM_.empty()) return ob::PlannerStatus::INVALID_START;
    if (goalM_.empty()) return ob::PlannerStatus::INVALID_GOAL;
    if (!sampler_) sampler_ = si_->allocValidStateSampler();
    ob::PathPtr solution;
    ob::State* work = si_->allocState();
    while (!ptc && !solution) {
      int chunk = 0;
      og::PRM::growRoadmap(ob::PlannerTerminationCondition([&] { return ptc || ++chunk > 10; }),
                           work);
      maybeConstructSolution(startM_, goalM_, solution);
    }
    si_->freeState(work);
    if (!solution) return ob::PlannerStatus::TIMEOUT;
    pdef_->addSolutionPath(solution, false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
  }
};

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;

const std::vector<std::pair<std::string, PlannerFactory>>& Factories() {
  static const std::vector<std::pair<std::string, PlannerFactory>> factories = {
      {"RRTConnect", [](const auto& si) { return std::make_shared<og::RRTConnect>(si); }},
      {"RRT", [](const auto& si) { return std::make_shared<og::RRT>(si); }},
      {"RRTstar", [](const auto& si) { return std::make_shared<og::RRTstar>(si); }},
      {"PRM", [](const auto& si) { return std::make_shared<SerialPrm>(si); }},
      {"KPIECE1", [](const auto& si) { return std::make_shared<og::KPIECE1>(si); }},
      {"BKPIECE1", [](const auto& si) { return std::make_shared<og::BKPIECE1>(si); }},
      {"LBKPIECE1", [](const auto& si) { return std::make_shared<og::LBKPIECE1>(si); }},
      {"BiTRRT", [](const auto& si) { return std::make_shared<og::BiTRRT>(si); }},
      {"EST", [](const auto& si) { return std::make_shared<og::EST>(si); }},
      {"SBL", [](const auto& si) { return std::make_shared<og::SBL>(si); }},
  };
  return factories;
}

const PlannerFactory* FindFactory(const std::string& name) {
  for (const auto& [n, f] : Factories()) {
    if (n == name) return &f;
  }
  return nullptr;
}

std::string JoinNames() {
  std::string out;
  for (const auto& n : JointPlanner::PlannerNames()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

void AppendBits(std::string* key, double v) {
  const auto bits = std::bit_cast<std::uint64_t>(v);
  key->append(reinterpret_cast<const char*>(&bits), sizeof bits);
}

}  // namespace

void InitializePlanning() {
  std::lock_guard<std::mutex> lock(OmplMutex());
  InitializeOmplOnce();
}

// --- JointTrajectory / TimeParameterize -----------------------------------------------------

Eigen::VectorXd JointTrajectory::PositionAt(double time_s) const {
  if (t.empty()) throw PlannerError("PositionAt on an empty trajectory");
  if (time_s <= t.front()) return q.front();
  if (time_s >= t.back()) return q.back();
  const auto it = std::upper_bound(t.begin(), t.end(), time_s);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double a = (time_s - t[i - 1]) / (t[i] - t[i - 1]);
  return q[i - 1] + a * (q[i] - q[i - 1]);
}

namespace {

void CheckTimingInput(const std::vector<Eigen::VectorXd>& path,
                      const Eigen::VectorXd& velocity_limits, double velocity_scale) {
  if (!(velocity_scale > 0.0 && velocity_scale <= 1.0)) {
    throw PlannerError("velocity_scale must be in (0, 1], got " + std::to_string(velocity_scale));
  }
  if (path.empty()) throw PlannerError("TimeParameterize: empty path");
  for (Eigen::Index j = 0; j < velocity_limits.size(); ++j) {
    if (!(velocity_limits[j] > 0.0) || !std::isfinite(velocity_limits[j])) {
      throw PlannerError("joint " + std::to_string(j) +
                         " has no positive velocity limit (URDF <limit velocity>): " +
                         std::to_string(velocity_limits[j]));
    }
  }
  for (const auto& q : path) {
    if (q.size() != velocity_limits.size()) {
      throw PlannerError("path waypoint has " + std::to_string(q.size()) + " values, limits " +
                         std::to_string(velocity_limits.size()));
    }
  }
}

void CheckAccelerationLimits(const Eigen::VectorXd& acceleration_limits, Eigen::Index dof) {
  if (acceleration_limits.size() != dof) {
    throw PlannerError("acceleration limits have " + std::to_string(acceleration_limits.size()) +
                       " values, the path " + std::to_string(dof));
  }
  for (Eigen::Index j = 0; j < dof; ++j) {
    if (!(acceleration_limits[j] > 0.0) || !std::isfinite(acceleration_limits[j])) {
      throw PlannerError(
          "joint " + std::to_string(j) +
          " has no positive finite acceleration limit: " + std::to_string(acceleration_limits[j]));
    }
  }
}

/// Per-segment timing: constant speed (`amax` empty) or rest-to-rest trapezoids.
JointTrajectory SegmentTiming(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& vmax,
                              const Eigen::VectorXd& amax, double sample_dt_s) {
  JointTrajectory traj;
  traj.t.push_back(0.0);
  traj.q.push_back(path.front());
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::VectorXd d = path[i] - traj.q.back();
    const Eigen::VectorXd ad = d.cwiseAbs();
    if (ad.maxCoeff() == 0.0) continue;
    // Normalized segment s in [0, 1]: q = q_prev + s d, |qdot_j| = |d_j| sdot.
    double sdot_max = std::numeric_limits<double>::infinity();
    double sddot_max = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < d.size(); ++j) {
      if (ad[j] > 0.0) sdot_max = std::min(sdot_max, vmax[j] / ad[j]);
      if (ad[j] > 0.0 && amax.size() > 0) sddot_max = std::min(sddot_max, amax[j] / ad[j]);
    }
    const double t0 = traj.t.back();
    const Eigen::VectorXd q0 = traj.q.back();
    if (amax.size() == 0) {
      traj.t.push_back(t0 + 1.0 / sdot_max);
      traj.q.push_back(path[i]);
      continue;
    }
    // Trapezoid (or triangle) for distance 1.
    double t_acc = sdot_max / sddot_max;
    double t_total, peak;
    if (sddot_max * t_acc * t_acc >= 1.0) {  // Triangle: never reaches sdot_max.
      t_acc = std::sqrt(1.0 / sddot_max);
      peak = sddot_max * t_acc;
      t_total = 2.0 * t_acc;
    } else {
      peak = sdot_max;
      t_total = 2.0 * t_acc + (1.0 - sddot_max * t_acc * t_acc) / sdot_max;
    }
    const auto s_at = [&](double tau) {
      if (tau <= t_acc) return 0.5 * sddot_max * tau * tau;
      if (tau >= t_total - t_acc) {
        const double r = t_total - tau;
        return 1.0 - 0.5 * sddot_max * r * r;
      }
      return 0.5 * sddot_max * t_acc * t_acc + peak * (tau - t_acc);
    };
    const int n = std::max(1, static_cast<int>(std::ceil(t_total / sample_dt_s)));
    for (int k = 1; k <= n; ++k) {
      const double tau = t_total * k / n;
      traj.t.push_back(t0 + tau);
      traj.q.push_back(k == n ? path[i] : Eigen::VectorXd(q0 + std::min(1.0, s_at(tau)) * d));
    }
  }
  return traj;
}

/// Fastest time over an interval of length h between squared path speeds b0 and b1, with the
/// path acceleration within `a` and the squared speed within `cap`: accelerate, coast, brake.
double IntervalSeconds(double b0, double b1, double cap, double a, double h) {
  const double peak = std::max(std::min(cap, 0.5 * (b0 + b1) + a * h), std::max(b0, b1));
  const double v = std::sqrt(peak);
  const double coast = std::max(0.0, h - (peak - b0) / (2.0 * a) - (peak - b1) / (2.0 * a));
  return (v - std::sqrt(b0)) / a + (v - std::sqrt(b1)) / a + (v > 0.0 ? coast / v : 0.0);
}

}  // namespace

JointTrajectory TimeParameterize(const std::vector<Eigen::VectorXd>& path,
                                 const Eigen::VectorXd& velocity_limits,
                                 const TimingOptions& options) {
  if (!(options.velocity_scale > 0.0 && options.velocity_scale <= 1.0)) {
    throw PlannerError("velocity_scale must be in (0, 1], got " +
                       std::to_string(options.velocity_scale));
  }
  if (!(options.acceleration_rad_per_s2 >= 0.0) ||
      !std::isfinite(options.acceleration_rad_per_s2)) {
    throw PlannerError("acceleration_rad_per_s2 must be >= 0 and finite");
  }
  if (options.acceleration_rad_per_s2 > 0.0 && !(options.sample_dt_s > 0.0)) {
    throw PlannerError("sample_dt_s must be positive");
  }
  CheckTimingInput(path, velocity_limits, options.velocity_scale);
  const Eigen::VectorXd amax =
      options.acceleration_rad_per_s2 > 0.0
          ? Eigen::VectorXd::Constant(velocity_limits.size(), options.acceleration_rad_per_s2)
          : Eigen::VectorXd();
  return SegmentTiming(path, velocity_limits * options.velocity_scale, amax, options.sample_dt_s);
}

JointTrajectory RestToRestTrapezoids(const std::vector<Eigen::VectorXd>& path,
                                     const Eigen::VectorXd& velocity_limits,
                                     const Eigen::VectorXd& acceleration_limits,
                                     double velocity_scale, double sample_dt_s) {
  CheckTimingInput(path, velocity_limits, velocity_scale);
  CheckAccelerationLimits(acceleration_limits, velocity_limits.size());
  if (!(sample_dt_s > 0.0) || !std::isfinite(sample_dt_s))
    throw PlannerError("sample_dt_s must be positive");
  return SegmentTiming(path, velocity_limits * velocity_scale, acceleration_limits, sample_dt_s);
}

JointTrajectory TimeOptimalParameterize(const std::vector<Eigen::VectorXd>& path,
                                        const Eigen::VectorXd& velocity_limits,
                                        const Eigen::VectorXd& acceleration_limits,
                                        const TimeOptimalOptions& options) {
  CheckTimingInput(path, velocity_limits, options.velocity_scale);
  CheckAccelerationLimits(acceleration_limits, velocity_limits.size());
  if (!(options.max_step_rad > 0.0) || !std::isfinite(options.max_step_rad))
    throw PlannerError("max_step_rad must be positive");
  const Eigen::VectorXd vmax = velocity_limits * options.velocity_scale;
  const Eigen::VectorXd& amax = acceleration_limits;
  constexpr double kInf = std::numeric_limits<double>::infinity();

  // The dense sampling: every waypoint (repeats dropped), each segment cut into equal intervals.
  std::vector<Eigen::VectorXd> q{path.front()};
  std::vector<double> h;           // interval lengths (joint-space Euclidean)
  std::vector<Eigen::VectorXd> u;  // interval directions dq/ds (unit)
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::VectorXd start = q.back();
    const Eigen::VectorXd d = path[k] - start;
    if (d.cwiseAbs().maxCoeff() == 0.0) continue;
    const double len = d.norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / options.max_step_rad)));
    for (int m = 1; m <= n; ++m) {
      q.push_back(m == n ? path[k] : Eigen::VectorXd(start + d * (static_cast<double>(m) / n)));
      h.push_back(len / n);
      u.push_back(d / len);
    }
  }
  const std::size_t n = h.size();
  if (n == 0) return JointTrajectory{{0.0}, {q.front()}};

  // Per interval: the squared-speed cap of the velocity limits and the path acceleration.
  std::vector<double> cap(n, kInf), alpha(n, kInf);
  for (std::size_t i = 0; i < n; ++i) {
    double rate = kInf;
    for (Eigen::Index j = 0; j < u[i].size(); ++j) {
      const double c = std::abs(u[i][j]);
      if (c == 0.0) continue;
      rate = std::min(rate, vmax[j] / c);
      alpha[i] = std::min(alpha[i], amax[j] / c);
    }
    cap[i] = rate * rate;
  }
  std::vector<double> bmax(n + 1, kInf);
  bmax[0] = bmax[n] = 0.0;
  // Turns: half of each joint's acceleration goes to the direction change, half to the path.
  std::vector<bool> half(n, false);
  for (std::size_t c = 1; c < n; ++c) {
    const Eigen::VectorXd du = u[c] - u[c - 1];
    if (du.cwiseAbs().maxCoeff() <= 1e-12) continue;  // straight on (up to rounding)
    const double hmin = std::min(h[c - 1], h[c]);
    double turn_cap = kInf;
    for (Eigen::Index j = 0; j < du.size(); ++j) {
      if (du[j] != 0.0) turn_cap = std::min(turn_cap, 0.5 * amax[j] * hmin / std::abs(du[j]));
    }
    const double from_rest = 2.0 * std::min(alpha[c - 1], alpha[c]) * std::max(h[c - 1], h[c]);
    if (turn_cap > from_rest) {
      cap[c - 1] = std::min(cap[c - 1], turn_cap);
      cap[c] = std::min(cap[c], turn_cap);
      half[c - 1] = half[c] = true;
    } else {
      bmax[c] = 0.0;  // too sharp: passed at rest
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (half[i]) alpha[i] *= 0.5;
    bmax[i] = std::min(bmax[i], cap[i]);
    bmax[i + 1] = std::min(bmax[i + 1], cap[i]);
  }
  // Forward (accelerate) and backward (decelerate) passes on the squared speed.
  std::vector<double> b(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    b[i + 1] = std::min(bmax[i + 1], b[i] + 2.0 * alpha[i] * h[i]);
  for (std::size_t i = n; i-- > 0;) b[i] = std::min(b[i], b[i + 1] + 2.0 * alpha[i] * h[i]);

  JointTrajectory traj;
  traj.t.reserve(n + 1);
  traj.t.push_back(0.0);
  for (std::size_t i = 0; i < n; ++i)
    traj.t.push_back(traj.t.back() + IntervalSeconds(b[i], b[i + 1], cap[i], alpha[i], h[i]));
  traj.q = std::move(q);
  JointTrajectory trapezoids = SegmentTiming(path, vmax, amax, 0.01);
  if (trapezoids.duration_s() < traj.duration_s()) return trapezoids;
  return traj;
}

// --- PlanCache -------------------------------------------------------------------------------

std::string PlanCache::Key(std::uint64_t scene_hash, const Eigen::VectorXd& start,
                           const Eigen::VectorXd& goal, const PlannerOptions& options) {
  std::string key;
  key.append(reinterpret_cast<const char*>(&scene_hash), sizeof scene_hash);
  for (Eigen::Index i = 0; i < start.size(); ++i) AppendBits(&key, start[i]);
  key.push_back('|');
  for (Eigen::Index i = 0; i < goal.size(); ++i) AppendBits(&key, goal[i]);
  key.push_back('|');
  key += options.planner;
  key.push_back('|');
  key += std::to_string(options.seed) + "," + std::to_string(options.max_iterations) + "," +
         std::to_string(options.simplify) + "," + std::to_string(options.simplify_rounds) + ",";
  AppendBits(&key, options.range_rad);
  return key;
}

bool PlanCache::Find(const std::string& key, PlanResult* result) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = plans_.find(key);
  if (it == plans_.end()) {
    ++misses_;
    return false;
  }
  ++hits_;
  *result = it->second;
  result->from_cache = true;
  return true;
}

void PlanCache::Insert(const std::string& key, const PlanResult& result) {
  std::lock_guard<std::mutex> lock(mutex_);
  plans_.emplace(key, result);
}

std::size_t PlanCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return plans_.size();
}
std::uint64_t PlanCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}
std::uint64_t PlanCache::misses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return misses_;
}
void PlanCache::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  plans_.clear();
  hits_ = misses_ = 0;
}

// --- JointPlanner ----------------------------------------------------------------------------

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kDirect:
      return "direct";
    case PlanStatus::kPlanned:
      return "planned";
    case PlanStatus::kStartInvalid:
      return "start invalid";
    case PlanStatus::kGoalInvalid:
      return "goal invalid";
    case PlanStatus::kFailed:
      return "failed";
  }
  return "?";
}

const std::vector<std::string>& JointPlanner::PlannerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& [n, f] : Factories()) out.push_back(n);
    return out;
  }();
  return names;
}

JointPlanner::JointPlanner(const CollisionScene& scene, PlannerOptions options,
                           std::shared_ptr<PlanCache> cache)
    : scene_(scene), options_(std::move(options)), cache_(std::move(cache)) {
  if (FindFactory(options_.planner) == nullptr) {
    throw PlannerError("unknown planner '" + options_.planner +
                       "'; valid planners: " + JoinNames());
  }
  if (options_.max_iterations <= 0) {
    throw PlannerError("max_iterations must be positive, got " +
                       std::to_string(options_.max_iterations));
  }
  if (!std::isfinite(options_.range_rad)) throw PlannerError("range_rad must be finite");
  if (options_.seed == 0) options_.seed = 1;
}

JointPlanner::~JointPlanner() = default;

PlanResult JointPlanner::Plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal) const {
  const int dof = scene_.robot().dof();
  if (start.size() != dof || goal.size() != dof) {
    throw PlannerError("Plan: start has " + std::to_string(start.size()) + " and goal " +
                       std::to_string(goal.size()) + " joint values; the robot has " +
                       std::to_string(dof));
  }
  std::string key;
  if (cache_) {
    key = PlanCache::Key(scene_.GeometryHash(), start, goal, options_);
    PlanResult cached;
    if (cache_->Find(key, &cached)) return cached;
  }
  PlanResult result = PlanUncached(start, goal);
  if (cache_) cache_->Insert(key, result);
  return result;
}

PlanResult JointPlanner::PlanUncached(const Eigen::VectorXd& start,
                                      const Eigen::VectorXd& goal) const {
  const RobotModel& robot = scene_.robot();
  const int dof = robot.dof();
  PlanResult result;
  const auto describe = [&](const Eigen::VectorXd& q, const char* what, PlanStatus status) {
    if (!robot.WithinLimits(q)) {
      result.status = status;
      result.message = std::string(what) + " is outside the joint limits";
      return false;
    }
    const CollisionReport c = scene_.CheckState(q);
    if (c.collision) {
      result.status = status;
      result.message =
          std::string(what) + " is in collision: '" + c.body_a + "' with '" + c.body_b + "'";
      return false;
    }
    return true;
  };
  if (!describe(start, "start", PlanStatus::kStartInvalid)) return result;
  if (!describe(goal, "goal", PlanStatus::kGoalInvalid)) return result;
  if (!scene_.CheckMotion(start, goal).collision) {
    result.status = PlanStatus::kDirect;
    result.path = {start, goal};
    return result;
  }

  std::lock_guard<std::mutex> lock(OmplMutex());
  InitializeOmplOnce();
  ompl::RNG::setSeed(options_.seed);  // Restarts the seed sequence: history-independent.

  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
  ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  for (int j = 0; j < dof; ++j) {
    bounds.setLow(static_cast<unsigned>(j), lo[j]);
    bounds.setHigh(static_cast<unsigned>(j), hi[j]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<SceneValidityChecker>(si, scene_));
  MotionMemo memo(scene_);
  si->setMotionValidator(std::make_shared<SceneMotionValidator>(si, scene_, &memo));
  si->setup();

  ob::ScopedState<> s(space), g(space);
  FromVector(start, s.get());
  FromVector(goal, g.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g);
  // Any path satisfies the objective, so optimizing planners (RRTstar) stop at the first
  // solution; the simplifier shortens it afterwards.
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(objective->infiniteCost());
  pdef->setOptimizationObjective(objective);

  ob::PlannerPtr planner = (*FindFactory(options_.planner))(si);
  const double range = options_.range_rad >= 0.0          ? options_.range_rad
                       : options_.planner == "RRTConnect" ? 0.0
                                                          : 0.8;
  if (range > 0.0 && planner->params().hasParam("range")) {
    planner->params().setParam("range", std::to_string(range));
  }
  planner->setProblemDefinition(pdef);
  planner->setup();

  int count = 0;
  const int max_iterations = options_.max_iterations;
  const ob::PlannerTerminationCondition ptc(
      [&] { return ++count > max_iterations || pdef->hasExactSolution(); });
  const ob::PlannerStatus status = planner->solve(ptc);
  result.iterations = std::min(count, max_iterations);
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    result.status = PlanStatus::kFailed;
    result.message = "planner " + options_.planner + " found no path within " +
                     std::to_string(max_iterations) + " iterations (" + status.asString() + ")";
    return result;
  }
  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  const auto to_waypoints = [&](const og::PathGeometric& p) {
    std::vector<Eigen::VectorXd> out;
    for (std::size_t i = 0; i < p.getStateCount(); ++i) out.push_back(ToVector(p.getState(i), dof));
    out.front() = start;
    out.back() = goal;
    return out;
  };
  std::vector<Eigen::VectorXd> raw = to_waypoints(path);
  if (options_.simplify) {
    og::PathSimplifier simplifier(si);
    for (int round = 0; round < options_.simplify_rounds; ++round) {
      const bool a = simplifier.reduceVertices(path);
      const bool b = path.getStateCount() > 2 && simplifier.shortcutPath(path);
      if (!a && !b) break;
    }
    simplifier.reduceVertices(path);
  }
  // The final check: every segment continuous-checked (CheckMotion), taking the answers of
  // the identical checks made while planning and simplifying.
  const auto path_free = [&](const std::vector<Eigen::VectorXd>& p) {
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      if (memo.Check(p[i], p[i + 1]).collision) return false;
    }
    return true;
  };
  std::vector<Eigen::VectorXd> waypoints = to_waypoints(path);
  bool free = path_free(waypoints);
  if (!free) {  // Never expected; be safe.
    waypoints = raw;
    free = path_free(waypoints);
  }
  if (!free) {
    result.status = PlanStatus::kFailed;
    result.message = "planned path fails the continuous check";
    return result;
  }
  result.status = PlanStatus::kPlanned;
  result.path = std::move(waypoints);
  return result;
}

// --- SpliceDetour ----------------------------------------------------------------------------

SpliceResult SpliceDetour(const JointPlanner& planner, const CollisionScene& scene,
                          const std::vector<Eigen::VectorXd>& path, int keep_prefix,
                          int keep_suffix) {
  SpliceResult out;
  out.path = path;
  const int n = static_cast<int>(path.size());
  if (n < 2) {
    out.ok = n == 1 && !scene.InCollision(path.front());
    if (!out.ok) out.message = n == 0 ? "empty path" : "single waypoint in collision";
    return out;
  }
  keep_prefix = std::clamp(keep_prefix, 1, n);
  keep_suffix = std::clamp(keep_suffix, 1, n);
  int first = -1, last = -1;
  for (int i = 0; i + 1 < n; ++i) {
    const MotionReport r =
        scene.CheckMotion(path[static_cast<std::size_t>(i)], path[static_cast<std::size_t>(i + 1)]);
    if (r.collision) {
      if (first < 0) first = i;
      last = i;
    }
  }
  if (first < 0) {
    out.ok = true;
    return out;
  }
  const int begin = first, end = last + 1;
  if (begin < keep_prefix - 1 || end > n - keep_suffix) {
    std::ostringstream msg;
    msg << "collision in segments " << first << ".." << last
        << " reaches the kept waypoints (first " << keep_prefix << ", last " << keep_suffix
        << " of " << n << ")";
    out.message = msg.str();
    return out;
  }
  out.plan =
      planner.Plan(path[static_cast<std::size_t>(begin)], path[static_cast<std::size_t>(end)]);
  if (!out.plan.ok()) {
    out.message = "detour from waypoint " + std::to_string(begin) + " to " + std::to_string(end) +
                  ": " + out.plan.message;
    return out;
  }
  out.path.assign(path.begin(), path.begin() + begin);
  out.path.insert(out.path.end(), out.plan.path.begin(), out.plan.path.end());
  out.path.insert(out.path.end(), path.begin() + end + 1, path.end());
  out.ok = true;
  out.changed = true;
  out.replaced_begin = begin;
  out.replaced_end = end;
  return out;
}

}  // namespace robosched::planning
