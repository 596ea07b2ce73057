#include "robosched/sim/engine/process_context.hpp"

#include <algorithm>

#include "robosched/behaviors/frame.hpp"

namespace robosched::engine {

Pose TimedPath::PoseAt(std::int64_t t) const {
  if (poses.empty()) return {};
  if (t <= arrive.front()) return poses.front();
  // Last sample whose arrival is <= t.
  auto it = std::upper_bound(arrive.begin(), arrive.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - arrive.begin()) - 1;
  if (k + 1 >= poses.size() || t <= depart[k]) return poses[k];
  const double span = static_cast<double>(arrive[k + 1] - depart[k]);
  const double s = span > 0 ? static_cast<double>(t - depart[k]) / span : 1.0;
  return Interpolate(poses[k], poses[k + 1], s);
}

TimedPath BuildTimedPath(const Transition& transition,
                         const std::function<Pose(const std::string&)>& resolve,
                         const std::map<std::string, ResourceIndex>* refs,
                         const MotionModel& motion, const RobotLimits& limits) {
  TimedPath path;
  const Action& a = transition.action;
  if (a.IsAbstract()) {
    path.abstract = true;
    path.duration = SimTime::Seconds(*a.fixed_duration_s).ns();
    return path;
  }
  const auto& samples = a.segment.samples;
  path.poses = SegmentToWorld(a.frame, a.segment, resolve);
  std::int64_t t_ns = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (k > 0) {
      t_ns +=
          motion.StepDuration(path.poses[k - 1], path.poses[k], samples[k].t_s - samples[k - 1].t_s)
              .ns();
    }
    path.arrive.push_back(t_ns);
    for (const auto& tc : a.tools) {
      if (tc.sample != k) continue;
      t_ns +=
          SimTime::Seconds(tc.kind == ToolCommand::Kind::kClose ? limits.grasp_s : limits.release_s)
              .ns();
      TimedPath::Tool tool{t_ns, k, tc.kind, std::nullopt};
      if (refs && !tc.object.empty()) {
        auto it = refs->find(tc.object);
        if (it != refs->end()) tool.object = it->second;
      }
      path.tools.push_back(tool);
    }
    path.depart.push_back(t_ns);
  }
  path.duration = t_ns;
  return path;
}

void FillTaskCommand(RobotCommand& cmd, const TimedPath& path, std::int64_t from,
                     std::size_t next_tool, const Pose& tcp, std::optional<ResourceIndex> holding,
                     const std::vector<Resource>& resources) {
  if (path.abstract) {
    cmd.samples = {{0, tcp}, {cmd.duration_ns, tcp}};
    return;
  }
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> index(path.poses.size(), kNone);
  cmd.samples.push_back({0, path.PoseAt(from)});
  for (std::size_t k = 0; k < path.poses.size(); ++k) {
    if (path.arrive[k] > from) {
      cmd.samples.push_back({path.arrive[k] - from, path.poses[k]});
      index[k] = cmd.samples.size() - 1;
    } else if (path.depart[k] > from) {
      index[k] = 0;  // resting at sample k when the command starts
    }
    if (index[k] != kNone && path.depart[k] > std::max(path.arrive[k], from))
      cmd.samples.push_back({path.depart[k] - from, path.poses[k]});
  }
  // The object each step grasps or lets go of (a release names the object then held).
  constexpr ResourceIndex kEmpty = static_cast<ResourceIndex>(-1);
  ResourceIndex held = holding ? *holding : kEmpty;
  for (std::size_t t = next_tool; t < path.tools.size(); ++t) {
    const auto& tool = path.tools[t];
    GripperStep step;
    step.t_ns = std::max<std::int64_t>(0, tool.at - from);
    step.after_sample = index[tool.sample] == kNone ? 0 : index[tool.sample];
    step.close = tool.kind == ToolCommand::Kind::kClose;
    if (step.close) {
      if (tool.object && held == kEmpty) held = *tool.object;
      if (tool.object) step.object = resources[*tool.object].id;
    } else if (held != kEmpty) {
      step.object = resources[held].id;
      held = kEmpty;
    }
    cmd.gripper.push_back(std::move(step));
  }
}

Pose RefPose(const Kernel& kernel, ProcessId p, ProcessContext& ctx, const std::string& ref) {
  auto it = ctx.frame_poses.find(ref);
  if (it != ctx.frame_poses.end()) return it->second;
  if (auto r = kernel.Bound(p, ref)) {
    const Pose pose = kernel.resources()[*r].pose;
    if (!kernel.resources()[*r].preemptive) ctx.frame_poses[ref] = pose;
    return pose;
  }
  return Pose::Identity();
}

void AnchorArm(const Kernel& kernel, ProcessId p, ProcessContext& ctx, const Pose& tcp) {
  for (const auto& t : kernel.behavior_of(p).transitions()) {
    for (const auto& c : t.conditions) {
      if (c.type == "arm" && !c.ref.empty()) ctx.frame_poses[c.ref] = tcp;
    }
  }
  ctx.arm_anchored = true;
}

std::vector<std::int64_t> NominalDurations(const Kernel& kernel, ProcessId p, ProcessContext& ctx,
                                           const MotionModel& motion, const RobotLimits& limits,
                                           const Pose& home) {
  const Behavior& beh = kernel.behavior_of(p);
  std::vector<std::int64_t> out;
  for (const auto& t : beh.transitions()) {
    auto resolve = [&](const std::string& ref) -> Pose {
      if (kernel.Bound(p, ref) || ctx.frame_poses.count(ref)) return RefPose(kernel, p, ctx, ref);
      for (const auto& c : t.conditions) {
        if (c.ref != ref) continue;
        if (c.type == "arm") return home;
        for (const auto& r : kernel.resources()) {
          if (Match(c, r)) return r.pose;
        }
      }
      return Pose::Identity();
    };
    out.push_back(BuildTimedPath(t, resolve, nullptr, motion, limits).duration);
  }
  return out;
}

std::int64_t RemainingNominal(const Kernel& kernel, ProcessId p, const ProcessContext& ctx,
                              std::int64_t running_ns) {
  const Process& proc = kernel.process(p);
  const Behavior& beh = kernel.behavior_of(p);
  std::int64_t rem = 0;
  std::size_t state = proc.state;
  if (proc.current_transition && ctx.path) {
    rem += ctx.path->duration - (ctx.progress + running_ns);
    state = beh.transitions()[*proc.current_transition].to;
  }
  for (std::size_t guard = 0; guard < beh.transitions().size() && !beh.IsFinal(state); ++guard) {
    const auto& out = kernel.Outgoing(proc.behavior, state);
    if (out.empty()) break;
    rem += ctx.nominal[out.front()];
    state = beh.transitions()[out.front()].to;
  }
  return rem;
}

}  // namespace robosched::engine
