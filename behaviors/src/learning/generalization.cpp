#include "robosched/behaviors/learning/generalization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>

#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/common/json_writer.hpp"

namespace robosched::learning {

Frame BuildFrame(const FrameSpec& spec, const FramePoses& poses) {
  return robosched::BuildFrame(spec, [&](const std::string& ref) -> Pose {
    auto it = poses.find(ref);
    if (it == poses.end()) {
      throw std::invalid_argument(fmt::format("no pose for frame ref '{}'", ref));
    }
    return it->second;
  });
}

std::vector<std::size_t> TransitionPath(const Behavior& b) {
  std::vector<std::size_t> path;
  std::set<std::size_t> visited;
  std::size_t state = b.initial_state();
  while (!b.IsFinal(state)) {
    if (!visited.insert(state).second) {
      throw std::invalid_argument(fmt::format("behavior '{}': state '{}' is visited twice (cycle)",
                                              b.name(), b.states()[state]));
    }
    const auto out = b.Outgoing(state);
    if (out.empty()) {
      throw std::invalid_argument(fmt::format(
          "behavior '{}': state '{}' has no outgoing transition", b.name(), b.states()[state]));
    }
    path.push_back(out.front());
    state = b.transitions()[out.front()].to;
  }
  return path;
}

SceneMatch MatchScene(const Behavior& b, const Scene& scene, const Scene* demo_scene) {
  // Conditions per object ref, refs in order of first appearance along the path.
  std::vector<std::string> refs;
  std::map<std::string, std::vector<const Condition*>> conds;
  for (std::size_t ti : TransitionPath(b)) {
    for (const auto& c : b.transitions()[ti].conditions) {
      if (c.ref == kArmRef || c.ref == kGripperRef || c.type == kArmRef || c.type == kGripperRef) {
        continue;
      }
      if (c.ref.empty()) continue;  // matched afresh; no frame can name it
      if (!conds.count(c.ref)) refs.push_back(c.ref);
      conds[c.ref].push_back(&c);
    }
  }
  SceneMatch m;
  m.poses[kArmRef] = scene.tcp_start;
  std::set<std::string> used;
  for (const auto& ref : refs) {
    std::vector<const SceneObject*> candidates;
    for (const auto& o : scene.objects) {
      if (used.count(o.resource.id)) continue;
      bool ok = true;
      for (const Condition* c : conds[ref]) ok = ok && Match(*c, o.resource);
      if (ok) candidates.push_back(&o);
    }
    if (candidates.empty()) {
      throw std::runtime_error(fmt::format(
          "behavior '{}': no object in the scene matches '{}' ({}){}", b.name(), ref,
          Describe(*conds[ref].front()),
          used.empty() ? "" : fmt::format("; already bound: {}", fmt::join(used, ", "))));
    }
    const SceneObject* demo_obj = demo_scene ? demo_scene->Find(ref) : nullptr;
    auto key = [&](const SceneObject* o) {
      double d = o->resource.id == ref ? 0.0 : 1.0;
      if (demo_obj) d = (o->resource.pose.position - demo_obj->resource.pose.position).norm();
      return std::make_pair(d, o->resource.id);
    };
    const SceneObject* best = *std::min_element(
        candidates.begin(), candidates.end(),
        [&](const SceneObject* a, const SceneObject* c) { return key(a) < key(c); });
    used.insert(best->resource.id);
    m.poses[ref] = best->resource.pose;
    m.object_of[ref] = best->resource.id;
  }
  return m;
}

Trajectory ActionToWorld(const Action& action, const FramePoses& poses, double t0_s) {
  const auto pose_of = [&](const std::string& ref) -> Pose {
    auto it = poses.find(ref);
    if (it == poses.end()) {
      throw std::invalid_argument(fmt::format("no pose for frame ref '{}'", ref));
    }
    return it->second;
  };
  return SegmentTrajectoryToWorld(action.frame, action.segment, pose_of, t0_s);
}

double BlendWeight(double tau, double k) {
  if (tau <= 0.0) return 1.0;
  if (tau >= 1.0) return 0.0;
  auto logistic = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  const double lo = logistic(-0.5 * k), hi = logistic(0.5 * k);
  return 1.0 - (logistic(k * (tau - 0.5)) - lo) / (hi - lo);
}

namespace {

struct Part {
  Trajectory world;
  bool exact = false;      ///< Object-frame segment: reproduced exactly, never corrected.
  bool corrected = false;  ///< Blending moved some of its samples.
  /// Progress transfer: orientation corrections are spread over the whole segment by arc-length
  /// progress instead of the blend window.
  bool spread = false;
  const Action* action = nullptr;
  std::size_t index = 0;  ///< Position along TransitionPath.
};

/// A rotation (unit quaternion taken the short way round, w >= 0) with its unit axis and half
/// angle, so that fractions of it cost one sine and cosine.
struct Turn {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double half_angle = 0.0;  ///< 0: the identity.

  explicit Turn(const Eigen::Quaterniond& rotation = Eigen::Quaterniond::Identity())
      : q(rotation.normalized()) {
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    const double half_sin = q.vec().norm();
    if (half_sin > 0.0) {
      axis = q.vec() / half_sin;
      half_angle = std::atan2(half_sin, q.w());
    }
  }
  /// slerp(identity, q, w) for w in [0, 1].
  Eigen::Quaterniond Part(double w) const {
    if (w >= 1.0) return q;
    const double a = w * half_angle;
    Eigen::Quaterniond r;
    r.w() = std::cos(a);
    r.vec() = std::sin(a) * axis;
    return r;
  }
};

/// The correction that moves one end sample of a part onto its target pose: a translation and a
/// rotation left-multiplied.
struct EndFix {
  bool on = false;
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Turn turn;
};

EndFix FixOnto(const Pose& from, const Pose& target) {
  EndFix f;
  f.on = true;
  f.dp = target.position - from.position;
  f.turn = Turn(target.orientation * from.orientation.conjugate());
  return f;
}

/// Pulls the samples of `part` near its ends onto the targets of `start` and `end` (where on):
/// the end sample gets the full correction, samples further than `window` seconds from it none,
/// a sigmoid in between (the window is at most half the part, so the two do not overlap). For a
/// spread part the orientation correction is instead slerp(start, end, u) over the whole part,
/// u the arc-length progress of its path: the extra rotation is spread along the path at the
/// rate of the progress, and a rotation both ends share (a turned travel direction) is undone
/// uniformly instead of turning there and back.
void Correct(Part& part, const EndFix& start, const EndFix& end, double window, double k) {
  if (!start.on && !end.on) return;
  part.corrected = true;
  auto& s = part.world.samples;
  const std::size_t n = s.size();
  const bool spread = part.spread && (start.turn.half_angle > 0.0 || end.turn.half_angle > 0.0);
  std::vector<double> u;
  Turn between;  // start^-1 end: slerp(start, end, u) = start between^u
  if (spread) {
    u = ArcLengthProgress(part.world);
    between = Turn(start.turn.q.conjugate() * end.turn.q);
  }
  const double t_first = s.front().t_s, t_last = s.back().t_s;
  auto weight = [&](double dist) {
    return window > 0.0 ? BlendWeight(dist / window, k) : (dist == 0.0 ? 1.0 : 0.0);
  };
  for (std::size_t j = 0; j < n; ++j) {
    auto& smp = s[j];
    const double ws = start.on ? weight(smp.t_s - t_first) : 0.0;
    const double we = end.on ? weight(t_last - smp.t_s) : 0.0;
    if (ws > 0.0) smp.pose.position += ws >= 1.0 ? start.dp : Eigen::Vector3d(ws * start.dp);
    if (we > 0.0) smp.pose.position += we >= 1.0 ? end.dp : Eigen::Vector3d(we * end.dp);
    if (spread) {
      const Eigen::Quaterniond d =
          between.half_angle > 0.0 ? start.turn.q * between.Part(u[j]) : start.turn.q;
      smp.pose.orientation = (d * smp.pose.orientation).normalized();
      continue;
    }
    const bool qs = start.turn.half_angle > 0.0 && ws > 0.0;
    const bool qe = end.turn.half_angle > 0.0 && we > 0.0;
    if (!qs && !qe) continue;
    Eigen::Quaterniond q = smp.pose.orientation;
    if (qs) q = start.turn.Part(ws) * q;
    if (qe) q = end.turn.Part(we) * q;
    smp.pose.orientation = q.normalized();
  }
}

/// Rotation angle between consecutive orientations, well conditioned near 0.
double StepAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

struct Speeds {
  double linear = 0.0, angular = 0.0;
};

/// Cheap upper bound of the rotation angle theta of a unit quaternion with |vec| = half_sin and
/// |w| = half_cos: theta / 2 <= tan(theta / 2) and theta <= pi sin(theta / 2); within a relative
/// 1e-5 of theta for the small steps between samples (theta < 0.01 rad).
double AngleBound(double half_sin, double half_cos) {
  const double pi_bound = std::numbers::pi * half_sin;
  return half_cos > 0.0 ? std::min(pi_bound, 2.0 * half_sin / half_cos) : pi_bound;
}

/// Peak linear and angular speed over the intervals of a trajectory (intervals of zero duration
/// skipped). The angle is computed exactly only where its cheap upper bound (AngleBound) could
/// beat the peak found so far.
Speeds PeakSpeeds(const std::vector<TrajectorySample>& s) {
  Speeds p;
  std::vector<double> bound(s.size(), 0.0);
  double lower = 0.0;
  for (std::size_t j = 0; j + 1 < s.size(); ++j) {
    const double dt = s[j + 1].t_s - s[j].t_s;
    if (!(dt > 0.0)) continue;
    const double inv_dt = 1.0 / dt;
    p.linear = std::max(p.linear, (s[j + 1].pose.position - s[j].pose.position).norm() * inv_dt);
    const Eigen::Quaterniond d = s[j].pose.orientation.conjugate() * s[j + 1].pose.orientation;
    const double half_sin = d.vec().norm();
    bound[j] = AngleBound(half_sin, std::abs(d.w())) * inv_dt;
    lower = std::max(lower, 2.0 * half_sin * inv_dt);  // theta >= 2 sin(theta / 2)
  }
  for (std::size_t j = 0; j + 1 < s.size(); ++j) {
    if (bound[j] < lower || bound[j] <= p.angular) continue;
    const double dt = s[j + 1].t_s - s[j].t_s;
    p.angular =
        std::max(p.angular, StepAngle(s[j].pose.orientation, s[j + 1].pose.orientation) / dt);
  }
  return p;
}

/// Does the action store its samples in a rigid frame (so its own speeds are the demo's)?
bool RigidStored(const Action& a) {
  return a.frame.kind != FrameSpec::Kind::kTransfer ||
         a.frame.transfer == TransferRepresentation::kProgress;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Rotation from the first to the last orientation of samples (identity for fewer than two).
Eigen::Quaterniond NetRotation(const std::vector<TrajectorySample>& s) {
  if (s.size() < 2) return Eigen::Quaterniond::Identity();
  return s.front().pose.orientation.conjugate() * s.back().pose.orientation;
}

/// Path length of samples, m.
double PathLengthOf(const std::vector<TrajectorySample>& s) {
  double len = 0.0;
  for (std::size_t j = 1; j < s.size(); ++j) {
    len += (s[j].pose.position - s[j - 1].pose.position).norm();
  }
  return len;
}

struct Limits {
  double linear = 0.0, angular = 0.0;  ///< m/s, rad/s; infinity: no limit.
};

/// The speed limits of one reproduced segment (docs/learning.md, "Timing"): the explicit limits
/// where set; else linear: the demonstrated segment's peak (rigidly stored segments only);
/// angular: the demonstrated peak, but at least the rate that the extra rotation of the
/// reproduction (the angle between its net rotation and the demonstration's) needs when spread
/// along the reproduced path at the linear limit.
Limits SegmentLimits(const Action& action, const std::vector<TrajectorySample>& world,
                     std::optional<double> linear_mps, std::optional<double> angular_rps) {
  Limits lim;
  const auto& demo = action.segment.samples;
  const bool rigid = RigidStored(action);
  Speeds peak;
  if (rigid && (!linear_mps || !angular_rps)) peak = PeakSpeeds(demo);
  lim.linear = linear_mps ? *linear_mps : (rigid && peak.linear > 0.0 ? peak.linear : kInf);
  if (angular_rps || !rigid) {
    lim.angular = angular_rps ? *angular_rps : kInf;
    return lim;
  }
  // The rotation the reproduction adds to the demonstrated one, spread along the path at the
  // linear limit (or over the demonstrated duration where that is not defined).
  const double extra = StepAngle(NetRotation(demo), NetRotation(world));
  double floor = 0.0;
  if (extra > 0.0) {
    const double length = PathLengthOf(world);
    const double duration = demo.size() > 1 ? demo.back().t_s - demo.front().t_s : 0.0;
    if (lim.linear < kInf && length > kStraightEpsM) {
      floor = extra * lim.linear / length;
    } else if (duration > 0.0) {
      floor = extra / duration;
    } else {
      floor = kInf;
    }
  }
  lim.angular = std::max(peak.angular, floor);
  if (!(lim.angular > 0.0)) lim.angular = kInf;
  return lim;
}

/// Slows the intervals of `s` that exceed the limits: interval j takes c_j times as long, c_j
/// >= its speed over the limit, smoothed (sliding maximum then moving average over +-h
/// intervals, which keeps c_j >= the ratio of every interval). Returns the added duration.
double Retime(std::vector<TrajectorySample>& s, double v_max, double w_max) {
  const std::size_t n = s.size();
  if (n < 2) return 0.0;
  std::vector<double> ratio(n - 1, 1.0);
  double worst = 1.0;
  for (std::size_t j = 0; j + 1 < n; ++j) {
    const double dt = s[j + 1].t_s - s[j].t_s;
    if (!(dt > 0.0)) continue;
    double r = (s[j + 1].pose.position - s[j].pose.position).norm() / dt / v_max;
    if (w_max < kInf) {
      const Eigen::Quaterniond d = s[j].pose.orientation.conjugate() * s[j + 1].pose.orientation;
      const double half_sin = d.vec().norm(), half_cos = std::abs(d.w());
      if (AngleBound(half_sin, half_cos) / dt > w_max) {
        r = std::max(r, 2.0 * std::atan2(half_sin, half_cos) / dt / w_max);
      }
    }
    ratio[j] = std::max(1.0, r);
    worst = std::max(worst, ratio[j]);
  }
  if (worst <= 1.0 + 1e-9) return 0.0;
  const double mean_dt = (s.back().t_s - s.front().t_s) / static_cast<double>(n - 1);
  const std::size_t h =
      static_cast<std::size_t>(std::clamp(std::round(0.1 / std::max(mean_dt, 1e-6)), 1.0, 50.0));
  const std::size_t m = n - 1;
  // Sliding maximum over [j - h, j + h] (monotone queue of indices, values decreasing), then its
  // moving average over the same window (prefix sums); O(m) for any h.
  std::vector<double> peak(m), factor(m), prefix(m + 1, 0.0);
  std::vector<std::size_t> queue(m);
  std::size_t head = 0, tail = 0, next = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t lo = j >= h ? j - h : 0, hi = std::min(m - 1, j + h);
    for (; next <= hi; ++next) {
      while (tail > head && ratio[queue[tail - 1]] <= ratio[next]) --tail;
      queue[tail++] = next;
    }
    while (queue[head] < lo) ++head;
    peak[j] = ratio[queue[head]];
    prefix[j + 1] = prefix[j] + peak[j];
  }
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t lo = j >= h ? j - h : 0, hi = std::min(m - 1, j + h);
    const double mean = (prefix[hi + 1] - prefix[lo]) / static_cast<double>(hi - lo + 1);
    factor[j] = std::max(ratio[j], mean);
  }
  const double old_end = s.back().t_s;
  double t = s.front().t_s, prev = s.front().t_s;
  for (std::size_t j = 0; j < m; ++j) {
    const double dt = s[j + 1].t_s - prev;
    prev = s[j + 1].t_s;
    t += dt * factor[j];
    s[j + 1].t_s = t;
  }
  return s.back().t_s - old_end;
}

std::vector<Part> ReproduceParts(const Behavior& b, const FramePoses& poses,
                                 const GeneralizeOptions& opt) {
  std::vector<Part> parts;
  double t0 = 0.0;
  const auto path = TransitionPath(b);
  for (std::size_t pi = 0; pi < path.size(); ++pi) {
    const Action& a = b.transitions()[path[pi]].action;
    if (a.IsAbstract() || a.segment.empty()) continue;
    Part p;
    p.world = ActionToWorld(a, poses, t0);
    p.exact = a.frame.kind == FrameSpec::Kind::kObject;
    p.spread = a.frame.kind == FrameSpec::Kind::kTransfer &&
               a.frame.transfer == TransferRepresentation::kProgress;
    p.action = &a;
    p.index = pi;
    t0 = p.world.samples.back().t_s;
    parts.push_back(std::move(p));
  }
  // Which boundaries share a sample (last of one part at the time of the first of the next).
  const std::size_t np = parts.size();
  std::vector<bool> shared(np > 0 ? np - 1 : 0, false);
  for (std::size_t k = 0; k + 1 < np; ++k) {
    shared[k] =
        std::abs(parts[k].world.samples.back().t_s - parts[k + 1].world.samples.front().t_s) < 1e-9;
  }
  if (opt.blend_window_s > 0.0) {
    // Targets from the unblended poses, then corrections (windows clamped to half a part).
    std::vector<Pose> target(shared.size());
    for (std::size_t k = 0; k < shared.size(); ++k) {
      const Pose& a = parts[k].world.samples.back().pose;
      const Pose& c = parts[k + 1].world.samples.front().pose;
      if (parts[k].exact && !parts[k + 1].exact) {
        target[k] = a;
      } else if (!parts[k].exact && parts[k + 1].exact) {
        target[k] = c;
      } else {
        target[k] = Interpolate(a, c, 0.5);
      }
    }
    // The corrections of each part's two ends, from the unblended poses, then one pass per part.
    std::vector<EndFix> at_start(np), at_end(np);
    for (std::size_t k = 0; k < shared.size(); ++k) {
      if (!shared[k]) continue;
      if (!parts[k].exact || parts[k + 1].exact) {
        at_end[k] = FixOnto(parts[k].world.samples.back().pose, target[k]);
      }
      if (!parts[k + 1].exact || parts[k].exact) {
        at_start[k + 1] = FixOnto(parts[k + 1].world.samples.front().pose, target[k]);
      }
    }
    for (std::size_t k = 0; k < np; ++k) {
      const double window = std::min(opt.blend_window_s, 0.5 * parts[k].world.Duration());
      Correct(parts[k], at_start[k], at_end[k], window, opt.sigmoid_steepness);
    }
  }
  if (opt.retime) {
    const SpeedLimit& own = b.max_speed();
    const std::optional<double> v_lim =
        opt.max_speed.linear_mps ? opt.max_speed.linear_mps : own.linear_mps;
    const std::optional<double> w_lim =
        opt.max_speed.angular_rps ? opt.max_speed.angular_rps : own.angular_rps;
    double shift = 0.0;
    for (auto& p : parts) {
      if (shift != 0.0) {
        for (auto& smp : p.world.samples) smp.t_s += shift;
      }
      // A rigid, uncorrected object segment moves exactly as demonstrated.
      if (!v_lim && !w_lim && p.exact && !p.corrected) continue;
      const Limits lim = SegmentLimits(*p.action, p.world.samples, v_lim, w_lim);
      if (lim.linear == kInf && lim.angular == kInf) continue;
      shift += Retime(p.world.samples, lim.linear, lim.angular);
    }
  }
  return parts;
}

Trajectory Concatenate(const std::vector<Part>& parts) {
  const std::size_t np = parts.size();
  auto shared = [&](std::size_t k) {
    return std::abs(parts[k].world.samples.back().t_s - parts[k + 1].world.samples.front().t_s) <
           1e-9;
  };
  // A shared boundary sample appears once, taken from the exact side.
  Trajectory out;
  std::size_t total = 0;
  for (const auto& p : parts) total += p.world.size();
  out.samples.reserve(total);
  for (std::size_t k = 0; k < np; ++k) {
    const auto& s = parts[k].world.samples;
    const bool skip_first = k > 0 && shared(k - 1) && !(parts[k].exact && !parts[k - 1].exact);
    const bool skip_last = k + 1 < np && shared(k) && parts[k + 1].exact && !parts[k].exact;
    const auto first = s.begin() + (skip_first ? 1 : 0);
    const auto last = s.end() - (skip_last ? 1 : 0);
    if (first < last) out.samples.insert(out.samples.end(), first, last);
  }
  return out;
}

std::string FrameName(const FrameSpec& f) {
  switch (f.kind) {
    case FrameSpec::Kind::kWorld:
      return "world";
    case FrameSpec::Kind::kObject:
      return fmt::format("object {}", f.from);
    case FrameSpec::Kind::kTransfer:
      return fmt::format("transfer {} -> {} ({})", f.from, f.to, ToString(f.transfer));
  }
  return "";
}

struct Shape {
  double length = 0.0, duration = 0.0, chord = 0.0, deviation = 0.0, peak_accel = 0.0;
  Speeds peak;
};

Shape Measure(const std::vector<TrajectorySample>& s) {
  Shape m;
  if (s.empty()) return m;
  const Eigen::Vector3d a = s.front().pose.position, b = s.back().pose.position;
  const Eigen::Vector3d ab = b - a;
  const double ab2 = ab.squaredNorm();
  m.chord = std::sqrt(ab2);
  m.duration = s.back().t_s - s.front().t_s;
  m.peak = PeakSpeeds(s);
  Eigen::Vector3d v_prev = Eigen::Vector3d::Zero();
  double dt_prev = 0.0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    const Eigen::Vector3d& p = s[j].pose.position;
    const double t =
        ab2 > kStraightEpsM * kStraightEpsM ? std::clamp((p - a).dot(ab) / ab2, 0.0, 1.0) : 0.0;
    m.deviation = std::max(m.deviation, (p - (a + t * ab)).norm());
    if (j + 1 < s.size()) {
      const double dt = s[j + 1].t_s - s[j].t_s;
      m.length += (s[j + 1].pose.position - p).norm();
      if (dt > 0.0) {
        const Eigen::Vector3d v = (s[j + 1].pose.position - p) / dt;
        if (dt_prev > 0.0) {
          m.peak_accel = std::max(m.peak_accel, (v - v_prev).norm() / (0.5 * (dt + dt_prev)));
        }
        v_prev = v;
        dt_prev = dt;
      }
    }
  }
  return m;
}

}  // namespace

Trajectory Reproduce(const Behavior& b, const FramePoses& poses, const GeneralizeOptions& opt) {
  return Concatenate(ReproduceParts(b, poses, opt));
}

QualityReport AssessReproduction(const Behavior& b, const FramePoses& poses,
                                 const FramePoses& demo_poses, const GeneralizeOptions& opt) {
  const std::vector<Part> now = ReproduceParts(b, poses, opt);
  const std::vector<Part> demo = ReproduceParts(b, demo_poses, opt);
  QualityReport r;
  for (std::size_t k = 0; k < now.size() && k < demo.size(); ++k) {
    const Shape m = Measure(now[k].world.samples), d = Measure(demo[k].world.samples);
    SegmentQuality q;
    q.index = now[k].index;
    q.frame = FrameName(now[k].action->frame);
    q.samples = now[k].world.size();
    q.length_m = m.length;
    q.duration_s = m.duration;
    q.peak_speed_mps = m.peak.linear;
    q.peak_angular_speed_rps = m.peak.angular;
    q.peak_acceleration_mps2 = m.peak_accel;
    q.stretch = now[k].exact ? 1.0 : (d.chord > kStraightEpsM ? m.chord / d.chord : 1.0);
    q.max_deviation_m = m.deviation;
    q.demo_length_m = d.length;
    q.demo_duration_s = d.duration;
    q.demo_peak_speed_mps = d.peak.linear;
    q.demo_max_deviation_m = d.deviation;
    if (q.stretch > kMaxStretch || q.stretch < 1.0 / kMaxStretch) {
      r.warnings.push_back(fmt::format(
          "segment {} ({}): stretch factor {:.2f} outside [1/{}, {}]: the scene is far from the "
          "demonstration's",
          q.index, q.frame, q.stretch, kMaxStretch, kMaxStretch));
    }
    if (q.max_deviation_m > q.demo_max_deviation_m + kHullMarginM) {
      r.warnings.push_back(fmt::format(
          "segment {} ({}): the path leaves the hull of its end points by {:.3f} m (demonstration: "
          "{:.3f} m, margin {} m)",
          q.index, q.frame, q.max_deviation_m, q.demo_max_deviation_m, kHullMarginM));
    }
    r.segments.push_back(q);
  }
  return r;
}

std::string QualityReportJson(const QualityReport& r) {
  Json segments = Json::array();
  for (const auto& q : r.segments) {
    segments.push_back({{"index", q.index},
                        {"frame", q.frame},
                        {"samples", q.samples},
                        {"length_m", q.length_m},
                        {"duration_s", q.duration_s},
                        {"peak_speed_mps", q.peak_speed_mps},
                        {"peak_angular_speed_rps", q.peak_angular_speed_rps},
                        {"peak_acceleration_mps2", q.peak_acceleration_mps2},
                        {"stretch", q.stretch},
                        {"max_deviation_m", q.max_deviation_m},
                        {"demo_length_m", q.demo_length_m},
                        {"demo_duration_s", q.demo_duration_s},
                        {"demo_peak_speed_mps", q.demo_peak_speed_mps},
                        {"demo_max_deviation_m", q.demo_max_deviation_m}});
  }
  const Json doc = {{"segments", std::move(segments)},
                    {"warnings", r.warnings},
                    {"limits", {{"max_stretch", kMaxStretch}, {"hull_margin_m", kHullMarginM}}}};
  static const JsonLayout kLayout = [] {
    JsonLayout l;  // shortest round-trip numbers
    l.break_top_level = true;
    l.broken_arrays = {"segments", "warnings"};
    l.open_empty_arrays = true;
    return l;
  }();
  return WriteJson(doc, kLayout);
}

std::string DescribeQuality(const QualityReport& r) {
  std::string out;
  for (const auto& q : r.segments) {
    out += fmt::format(
        "quality {:2}: {:<40} length {:.3f} m  {:.2f} s  peak {:.3f} m/s {:.2f} rad/s {:.2f} "
        "m/s^2  stretch {:.2f}  off-line {:.3f} m\n",
        q.index, q.frame, q.length_m, q.duration_s, q.peak_speed_mps, q.peak_angular_speed_rps,
        q.peak_acceleration_mps2, q.stretch, q.max_deviation_m);
  }
  for (const auto& w : r.warnings) out += fmt::format("warning: {}\n", w);
  return out;
}

Behavior ConvertTransfers(const Behavior& b, const FramePoses& demo_poses,
                          TransferRepresentation representation) {
  BehaviorBuilder builder(b.name());
  for (std::size_t i = 0; i < b.states().size(); ++i) builder.AddState(b.states()[i], b.IsFinal(i));
  builder.SetInitial(b.initial_state());
  builder.SetPlacementPolicy(b.placement_policy());
  builder.SetMaxSpeed(b.max_speed());
  const auto pose_of = [&](const std::string& ref) -> Pose {
    auto it = demo_poses.find(ref);
    if (it == demo_poses.end()) {
      throw std::invalid_argument(fmt::format("no pose for frame ref '{}'", ref));
    }
    return it->second;
  };
  for (Transition t : b.transitions()) {
    Action& a = t.action;
    if (!a.IsAbstract() && a.frame.kind == FrameSpec::Kind::kTransfer &&
        a.frame.transfer != representation && !a.segment.empty()) {
      const Trajectory world = ActionToWorld(a, demo_poses);
      FrameSpec spec = a.frame;
      spec.transfer = representation;
      Frame frame;
      if (representation == TransferRepresentation::kPaper) {
        spec.exit = spec.entry = Eigen::Vector3d::Zero();
        spec.length_m = 0.0;
        frame = robosched::BuildFrame(spec, pose_of);
      } else {
        spec.exit =
            Frame::FromPose(pose_of(spec.from)).ToFrame(world.samples.front().pose).position;
        spec.entry = Frame::FromPose(pose_of(spec.to)).ToFrame(world.samples.back().pose).position;
        spec.length_m = ProgressLength(spec, pose_of);
        frame = robosched::BuildFrame(spec, pose_of);
      }
      for (std::size_t j = 0; j < a.segment.size(); ++j) {
        a.segment.samples[j].pose = frame.ToFrame(world.samples[j].pose);
      }
      a.frame = spec;
    }
    builder.AddTransition(std::move(t));
  }
  return std::move(builder).Build();
}

Trajectory Generalize(const Behavior& behavior, const Scene& scene,
                      const GeneralizeOptions& options, const Scene* demo_scene) {
  return Reproduce(behavior, MatchScene(behavior, scene, demo_scene).poses, options);
}

}  // namespace robosched::learning
