#include "robosched/behaviors/learning/generalization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "robosched/behaviors/learning/learner.hpp"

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

Trajectory ActionToWorld(const Action& action, const Frame& frame, double t0_s) {
  Trajectory out;
  out.samples.reserve(action.segment.size());
  for (const auto& s : action.segment.samples) {
    TrajectorySample w;
    w.t_s = t0_s + s.t_s;
    w.pose = frame.ToWorld(s.pose);
    w.gripper = s.gripper;
    out.samples.push_back(w);
  }
  return out;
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
  bool exact = false;  ///< Object-frame segment: reproduced exactly, never corrected.
};

/// Pulls the samples of `part` near one end towards `target`: the end sample gets the full
/// correction, samples further than `window` seconds none, a sigmoid in between.
void Correct(Part& part, bool at_end, const Pose& target, double window, double k) {
  auto& s = part.world.samples;
  const TrajectorySample& end_sample = at_end ? s.back() : s.front();
  const Eigen::Vector3d dp = target.position - end_sample.pose.position;
  Eigen::Quaterniond dq = target.orientation * end_sample.pose.orientation.conjugate();
  dq.normalize();
  const double t_end = end_sample.t_s;
  for (std::size_t idx = 0; idx < s.size(); ++idx) {
    auto& smp = s[at_end ? s.size() - 1 - idx : idx];
    const double dist = std::abs(smp.t_s - t_end);
    const double w = window > 0.0 ? BlendWeight(dist / window, k) : (dist == 0.0 ? 1.0 : 0.0);
    if (w <= 0.0) break;
    if (w >= 1.0) {
      smp.pose.position += dp;
      smp.pose.orientation = (dq * smp.pose.orientation).normalized();
      continue;
    }
    smp.pose.position += w * dp;
    const Eigen::Quaterniond part_q = Eigen::Quaterniond::Identity().slerp(w, dq);
    smp.pose.orientation = (part_q * smp.pose.orientation).normalized();
  }
}

}  // namespace

Trajectory Reproduce(const Behavior& b, const FramePoses& poses, const GeneralizeOptions& opt) {
  std::vector<Part> parts;
  double t0 = 0.0;
  for (std::size_t ti : TransitionPath(b)) {
    const Action& a = b.transitions()[ti].action;
    if (a.IsAbstract() || a.segment.empty()) continue;
    Part p;
    p.world = ActionToWorld(a, BuildFrame(a.frame, poses), t0);
    p.exact = a.frame.kind == FrameSpec::Kind::kObject;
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
    for (std::size_t k = 0; k < shared.size(); ++k) {
      if (!shared[k]) continue;
      for (int side = 0; side < 2; ++side) {
        Part& p = parts[k + static_cast<std::size_t>(side)];
        const bool other_exact = parts[k + 1 - static_cast<std::size_t>(side)].exact;
        if (p.exact && !other_exact) continue;
        const double window = std::min(opt.blend_window_s, 0.5 * p.world.Duration());
        Correct(p, side == 0, target[k], window, opt.sigmoid_steepness);
      }
    }
  }
  // Concatenate; a shared boundary sample appears once, taken from the exact side.
  Trajectory out;
  std::size_t total = 0;
  for (const auto& p : parts) total += p.world.size();
  out.samples.reserve(total);
  for (std::size_t k = 0; k < np; ++k) {
    const auto& s = parts[k].world.samples;
    const bool skip_first = k > 0 && shared[k - 1] && !(parts[k].exact && !parts[k - 1].exact);
    const bool skip_last = k + 1 < np && shared[k] && parts[k + 1].exact && !parts[k].exact;
    const auto first = s.begin() + (skip_first ? 1 : 0);
    const auto last = s.end() - (skip_last ? 1 : 0);
    if (first < last) out.samples.insert(out.samples.end(), first, last);
  }
  return out;
}

Trajectory Generalize(const Behavior& behavior, const Scene& scene,
                      const GeneralizeOptions& options, const Scene* demo_scene) {
  return Reproduce(behavior, MatchScene(behavior, scene, demo_scene).poses, options);
}

}  // namespace robosched::learning
