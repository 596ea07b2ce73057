#pragma once
/// @file joint_planner.hpp
/// Joint-space replanning of colliding moves (OMPL behind a pimpl), time parameterization
/// under joint velocity (and optional acceleration) limits, splicing a planned detour into a
/// path, and a plan cache.
///
/// Determinism. OMPL seeds every RNG instance from one global seed generator, which is
/// seeded from the clock unless ompl::RNG::setSeed runs first. JointPlanner::Plan holds one
/// process-wide mutex, calls ompl::RNG::setSeed(options.seed) (which restarts the seed
/// sequence) and only then creates the OMPL objects of that plan; planners are bounded by a
/// counting termination condition (no timed condition, no thread; PRM runs a single-threaded
/// solve). So a plan depends only on (scene, start, goal, options): same seed, same plan, bit
/// for bit, whatever was planned before in the process and whether or not a cache answered.
/// The first Plan in the process also silences OMPL's console (LOG_NONE). Do not create OMPL
/// objects elsewhere in the process.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "robosched/planning/collision_scene.hpp"

namespace robosched::planning {

/// Silences OMPL's console and seeds its global generator (ompl::RNG::setSeed) once per
/// process. Plan calls it too; call it first thing in main (or in a test environment) when
/// anything else might create OMPL objects earlier.
void InitializePlanning();

/// Bad planner input: unknown planner name, wrong joint-vector size, bad limits.
struct PlannerError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A timed joint trajectory, piecewise linear between samples.
struct JointTrajectory {
  std::vector<double> t;           ///< s, strictly increasing, t.front() == 0.
  std::vector<Eigen::VectorXd> q;  ///< rad (m for prismatic joints), one per t.
  double duration_s() const { return t.empty() ? 0.0 : t.back(); }
  /// Linear interpolation at `time_s` (clamped to [0, duration]).
  Eigen::VectorXd PositionAt(double time_s) const;
};

struct TimingOptions {
  double velocity_scale = 1.0;  ///< Fraction of the robot's joint velocity limits, (0, 1].
  /// 0: per-segment max-velocity scaling: each straight segment at constant speed, the
  /// slowest joint at its limit (velocity jumps at waypoints). > 0: rest-to-rest trapezoid
  /// on every segment, every joint within velocity and this acceleration (rad/s^2).
  double acceleration_rad_per_s2 = 0.0;
  double sample_dt_s = 0.01;  ///< Trapezoid only: spacing of the output samples.
};

/// Times a piecewise-linear joint path; the geometric path is followed exactly (every sample
/// lies on it), so its collision check stays valid. Repeated waypoints are dropped.
JointTrajectory TimeParameterize(const std::vector<Eigen::VectorXd>& path,
                                 const Eigen::VectorXd& velocity_limits,
                                 const TimingOptions& options = {});

struct TimeOptimalOptions {
  double velocity_scale = 1.0;  ///< Fraction of the robot's joint velocity limits, (0, 1].
  /// Longest joint-space step (Euclidean, rad) between the samples of the path; every
  /// waypoint is a sample. The accelerations are those between consecutive samples.
  double max_step_rad = 0.01;
};

/// Time-optimal parameterisation of a piecewise-linear joint path under per-joint velocity
/// and acceleration limits, from rest to rest, following the path exactly (every sample lies on
/// it). The numerical-integration idea of TOPP on a dense sampling s_0..s_N of the path: the
/// squared path speed b_i at each sample is capped by the velocity limits, a forward pass
/// accelerates at the largest admissible rate (b_{i+1} <= b_i + 2 alpha_i h_i, alpha_i the
/// tightest a_j / |dq_j/ds| of the interval) and a backward pass decelerates likewise; each
/// interval is then timed by its fastest bang-coast-bang law between the two speeds. A waypoint
/// where the path turns is not a forced stop: the direction change at speed sqrt(b) over the
/// sampling costs |delta(dq_j/ds)| b / h of joint j's acceleration, so the two intervals around
/// it get half of every joint's acceleration and a speed cap that keeps the turn within the
/// other half; a turn too sharp for that (the cap below the speed the robot would reach from rest
/// within those intervals) is passed at rest. Accelerations, measured as the change of the
/// piecewise-constant joint velocity between consecutive samples over the time between the
/// intervals' midpoints, stay within the limits at every sample. The result is never slower than
/// rest-to-rest trapezoids per segment (RestToRestTrapezoids): when it would be (paths of only
/// sharp turns, where the halved accelerations cost more than the turns gain), those are
/// returned. On a single straight segment it is the analytic synchronised trapezoid.
/// `acceleration_limits`: one positive value per joint (rad/s^2, m/s^2 for prismatic joints).
JointTrajectory TimeOptimalParameterize(const std::vector<Eigen::VectorXd>& path,
                                        const Eigen::VectorXd& velocity_limits,
                                        const Eigen::VectorXd& acceleration_limits,
                                        const TimeOptimalOptions& options = {});

/// Rest-to-rest trapezoid on every segment with per-joint acceleration limits (the joints
/// synchronised, the tightest joint at its limit), samples every `sample_dt_s`.
JointTrajectory RestToRestTrapezoids(const std::vector<Eigen::VectorXd>& path,
                                     const Eigen::VectorXd& velocity_limits,
                                     const Eigen::VectorXd& acceleration_limits,
                                     double velocity_scale = 1.0, double sample_dt_s = 0.01);

struct PlannerOptions {
  std::string planner = "RRTConnect";  ///< See JointPlanner::PlannerNames().
  std::uint32_t seed = 1;              ///< OMPL seed (0 is mapped to 1, as OMPL does).
  /// Termination: the planner stops after this many evaluations of its termination
  /// condition (about one per planner iteration) or at the first exact solution.
  int max_iterations = 20000;
  /// Tree planners' step in joint space. < 0 (default): OMPL's own (0.2 x the space's
  /// extent, about 2.8 rad for a 7-joint arm) for RRTConnect, 0.8 rad for the others, whose
  /// long random edges otherwise make each continuous check costly. 0: OMPL's own.
  double range_rad = -1.0;
  bool simplify = true;     ///< PathSimplifier: reduceVertices + shortcutPath, no B-spline.
  int simplify_rounds = 3;  ///< Rounds of (reduceVertices, shortcutPath).
};

/// How a plan went (expected outcomes are values, not exceptions).
enum class PlanStatus {
  kDirect,        ///< The straight joint-space motion is free; path = {start, goal}.
  kPlanned,       ///< OMPL found a path.
  kStartInvalid,  ///< Start outside the limits or in collision.
  kGoalInvalid,   ///< Goal outside the limits or in collision.
  kFailed,        ///< No path within max_iterations.
};
const char* ToString(PlanStatus status);

struct PlanResult {
  PlanStatus status = PlanStatus::kFailed;
  std::vector<Eigen::VectorXd> path;  ///< Waypoints; front() == start, back() == goal exactly.
  std::string message;                ///< Why it failed; empty on success.
  int iterations = 0;                 ///< Termination-condition evaluations used.
  bool from_cache = false;
  bool ok() const { return status == PlanStatus::kDirect || status == PlanStatus::kPlanned; }
};

/// Thread-safe cache of plans keyed by the exact bits of start and goal, the scene's
/// GeometryHash() and the planner options. Plans are history independent (see above), so a
/// hit returns exactly what planning would have returned.
class PlanCache {
 public:
  /// Key of one query; exposed for tests.
  static std::string Key(std::uint64_t scene_hash, const Eigen::VectorXd& start,
                         const Eigen::VectorXd& goal, const PlannerOptions& options);
  bool Find(const std::string& key, PlanResult* result) const;
  void Insert(const std::string& key, const PlanResult& result);
  std::size_t size() const;
  std::uint64_t hits() const;
  std::uint64_t misses() const;
  void Clear();

 private:
  mutable std::mutex mutex_;
  std::map<std::string, PlanResult> plans_;
  mutable std::uint64_t hits_ = 0, misses_ = 0;
};

/// Replans moves in the joint space of a CollisionScene's robot.
class JointPlanner {
 public:
  /// Keeps a reference to `scene` (it must outlive the planner; not thread-safe, like the
  /// scene). Throws PlannerError on an unknown planner name, listing the valid ones.
  explicit JointPlanner(const CollisionScene& scene, PlannerOptions options = {},
                        std::shared_ptr<PlanCache> cache = nullptr);
  ~JointPlanner();

  /// Valid values of PlannerOptions::planner.
  static const std::vector<std::string>& PlannerNames();
  const PlannerOptions& options() const { return options_; }

  /// A collision-free path (continuous check) from start to goal: the straight motion when
  /// it is free, else an OMPL plan, simplified. Never throws for expected outcomes.
  PlanResult Plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal) const;

 private:
  PlanResult PlanUncached(const Eigen::VectorXd& start, const Eigen::VectorXd& goal) const;
  const CollisionScene& scene_;
  PlannerOptions options_;
  std::shared_ptr<PlanCache> cache_;
};

/// Result of SpliceDetour.
struct SpliceResult {
  bool ok = false;
  bool changed = false;               ///< False when the path was already free.
  std::vector<Eigen::VectorXd> path;  ///< The repaired path.
  int replaced_begin = -1;            ///< Waypoints path[begin+1 .. end-1] were replaced...
  int replaced_end = -1;              ///< ...by the plan from path[begin] to path[end].
  PlanResult plan;
  std::string message;
};

/// Repairs a joint path (e.g. the IK of a TCP path) whose middle collides: finds the first
/// and last colliding segments, plans from the last free waypoint before them to the first
/// free waypoint after them, and splices the plan in. The first `keep_prefix` and last
/// `keep_suffix` waypoints (object-frame segments, grasp approach) are kept exactly; a
/// collision inside them fails with a message.
SpliceResult SpliceDetour(const JointPlanner& planner, const CollisionScene& scene,
                          const std::vector<Eigen::VectorXd>& path, int keep_prefix = 1,
                          int keep_suffix = 1);

}  // namespace robosched::planning
