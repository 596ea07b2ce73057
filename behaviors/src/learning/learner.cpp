#include "robosched/behaviors/learning/learner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "robosched/behaviors/frame.hpp"

namespace robosched::learning {
namespace {

Condition ObjectCondition(const Resource& r, bool grasped, const std::string& behavior) {
  Condition c;
  c.ref = r.id;
  c.type = r.type;
  for (const auto& [name, value] : r.features) {
    FeatureRequirement req;
    req.name = name;
    req.op = FeatureRequirement::Op::kEquals;
    req.value = value;
    c.features.push_back(req);
  }
  if (grasped) {
    AppliedRequirement a;
    a.behavior = behavior;
    a.at_least = 0;
    a.at_most = 0;
    c.applied.push_back(a);
  }
  return c;
}

Condition RobotCondition(const char* ref) {
  Condition c;
  c.ref = ref;
  c.type = ref;
  return c;
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

/// Refuses a demonstration that never comes within the hull of any object.
void RefuseWithoutObjectApproach(const Trajectory& demo, const Scene& scene) {
  double best_excess = std::numeric_limits<double>::infinity();
  const SceneObject* best = nullptr;
  double best_d = 0.0, best_t = 0.0;
  for (const auto& o : scene.objects) {
    for (const auto& s : demo.samples) {
      const double d = (s.pose.position - o.resource.pose.position).norm();
      if (d < o.hull_radius_m) return;
      if (d - o.hull_radius_m < best_excess) {
        best_excess = d - o.hull_radius_m;
        best = &o;
        best_d = d;
        best_t = s.t_s;
      }
    }
  }
  if (best == nullptr) throw std::invalid_argument("the scene has no objects");
  throw std::invalid_argument(fmt::format(
      "the demonstration never comes within the hull of any object: nearest approach {:.3f} m to "
      "'{}' (hull radius {:.3f} m) at t = {:.3f} s; check the scene (object poses) or the hull "
      "radii (hull_radius_m)",
      best_d, best->resource.id, best->hull_radius_m, best_t));
}

/// A close outside the hull of the object it is attributed to: a warning up to twice the hull
/// radius, refused beyond (the gripper would close on nothing).
void CheckCloseNearObject(const TrajectorySample& s, std::size_t j, const ReferenceFrame& obj,
                          std::vector<std::string>& warnings) {
  const double d = (s.pose.position - obj.origin).norm();
  if (d < obj.d_max_m) return;
  const std::string what = fmt::format(
      "the gripper closes at t = {:.3f} s (sample {}) at ({:.3f}, {:.3f}, {:.3f}), {:.3f} m from "
      "the nearest object '{}' (hull radius {:.3f} m)",
      s.t_s, j, s.pose.position.x(), s.pose.position.y(), s.pose.position.z(), d, obj.ref,
      obj.d_max_m);
  if (d > 2.0 * obj.d_max_m) {
    throw std::invalid_argument(what +
                                ": it would grasp nothing (more than twice the hull "
                                "radius away); check the scene's object poses");
  }
  warnings.push_back(what + ": outside its hull, the grasp is attributed to it");
}

}  // namespace

std::vector<ReferenceFrame> BuildReferenceFrames(const Scene& scene) {
  std::vector<ReferenceFrame> frames;
  for (const auto& o : scene.objects) {
    ReferenceFrame f;
    f.ref = o.resource.id;
    f.origin = o.resource.pose.position;
    f.d_max_m = o.hull_radius_m;
    frames.push_back(f);
  }
  ReferenceFrame arm;
  arm.ref = kArmRef;
  arm.origin = scene.tcp_start.position;
  arm.d_max_m = scene.tcp_hull_radius_m;
  frames.push_back(arm);
  return frames;
}

LearnedDemonstration Learn(const Trajectory& demo, const Scene& scene, const LearnOptions& opt) {
  if (demo.size() < 2) throw std::invalid_argument("a demonstration needs at least two samples");
  if (opt.name.empty()) throw std::invalid_argument("the behavior needs a name");
  LearnedDemonstration out;
  out.frames = BuildReferenceFrames(scene);
  const SampleSet samples = SampleSet::From(demo);
  const EuclideanDistance euclid;
  std::vector<ReferenceFrame> frames = out.frames;
  if (dynamic_cast<const TemporalDistance*>(opt.distance) != nullptr) {
    SetClosestApproachTimes(frames, samples);
    out.frames = frames;
  }
  RefuseWithoutObjectApproach(demo, scene);
  out.segmentation = SegmentDemonstration(frames, samples, opt.distance ? *opt.distance : euclid);
  const auto& segments = out.segmentation.segments;
  const std::size_t arm_index = frames.size() - 1;
  const std::size_t n = demo.size();

  auto frame_pose = [&](int index) -> Pose {
    if (static_cast<std::size_t>(index) == arm_index) return scene.tcp_start;
    return scene.objects[static_cast<std::size_t>(index)].resource.pose;
  };
  auto is_object = [&](int index) { return static_cast<std::size_t>(index) != arm_index; };

  // Tool commands: gripper crossings of the threshold, attached to the segment owning the sample.
  struct Command {
    std::size_t sample;
    ToolCommand::Kind kind;
    std::string object;
  };
  std::vector<Command> commands;
  std::size_t seg_index = 0;
  for (std::size_t j = 1; j < n; ++j) {
    while (segments[seg_index].end <= j) ++seg_index;
    const double g0 = demo.samples[j - 1].gripper, g1 = demo.samples[j].gripper;
    if (g0 < opt.gripper_threshold && g1 >= opt.gripper_threshold) {
      const Segment& seg = segments[seg_index];
      int obj = -1;
      if (seg.kind == Segment::Kind::kObject && is_object(seg.frame)) {
        obj = seg.frame;
      } else {
        // Closing outside an object hull: the nearest object frame.
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < arm_index; ++i) {
          const double d = (frames[i].origin - demo.samples[j].pose.position).norm();
          if (d < best) {
            best = d;
            obj = static_cast<int>(i);
          }
        }
      }
      if (obj < 0) throw std::invalid_argument("gripper closes but the scene has no object");
      CheckCloseNearObject(demo.samples[j], j, frames[static_cast<std::size_t>(obj)], out.warnings);
      commands.push_back({j, ToolCommand::Kind::kClose, frames[static_cast<std::size_t>(obj)].ref});
      if (!Contains(out.grasped, commands.back().object))
        out.grasped.push_back(commands.back().object);
    } else if (g0 >= opt.gripper_threshold && g1 < opt.gripper_threshold) {
      commands.push_back({j, ToolCommand::Kind::kOpen, ""});
    }
  }

  if (commands.empty()) {
    out.warnings.push_back(fmt::format(
        "the gripper never closes or opens (no sample crosses {}): the behavior only moves",
        opt.gripper_threshold));
  } else if (commands.back().kind == ToolCommand::Kind::kClose) {
    out.warnings.push_back(fmt::format(
        "the gripper closes on '{}' at t = {} s and never opens: the object stays grasped at the "
        "end",
        commands.back().object, demo.samples[commands.back().sample].t_s));
  }

  // Objects per segment, in order of first use.
  std::vector<std::vector<std::string>> seg_objects(segments.size());
  for (std::size_t k = 0; k < segments.size(); ++k) {
    for (int f : {segments[k].frame, segments[k].to_frame}) {
      if (is_object(f) && !Contains(seg_objects[k], frames[static_cast<std::size_t>(f)].ref)) {
        seg_objects[k].push_back(frames[static_cast<std::size_t>(f)].ref);
      }
    }
  }
  seg_index = 0;
  for (const auto& c : commands) {
    while (segments[seg_index].end <= c.sample) ++seg_index;
    if (!c.object.empty() && !Contains(seg_objects[seg_index], c.object)) {
      seg_objects[seg_index].push_back(c.object);
    }
  }
  for (const auto& objs : seg_objects) {
    for (const auto& o : objs) {
      if (!Contains(out.object_refs, o)) out.object_refs.push_back(o);
    }
  }
  if (opt.bind_all_objects_at_start && !segments.empty()) {
    for (const auto& o : out.object_refs) {
      if (!Contains(seg_objects[0], o)) seg_objects[0].push_back(o);
    }
  }

  BehaviorBuilder builder(opt.name);
  for (std::size_t k = 0; k < segments.size(); ++k) builder.AddState(fmt::format("s{}", k));
  const std::size_t final_state = builder.AddState("done", true);
  builder.SetInitial(0);
  std::size_t cmd_index = 0;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const Segment& seg = segments[k];
    Transition tr;
    tr.from = k;
    tr.to = k + 1 < segments.size() ? k + 1 : final_state;
    tr.conditions.push_back(RobotCondition(kArmRef));
    tr.conditions.push_back(RobotCondition(kGripperRef));
    for (const auto& id : seg_objects[k]) {
      tr.conditions.push_back(
          ObjectCondition(scene.Find(id)->resource, Contains(out.grasped, id), opt.name));
    }
    Frame frame;
    Action& a = tr.action;
    const auto& pf = frames[static_cast<std::size_t>(seg.frame)];
    if (seg.kind == Segment::Kind::kObject) {
      a.frame.kind = FrameSpec::Kind::kObject;
      a.frame.from = pf.ref;
      frame = Frame::FromPose(frame_pose(seg.frame));
    } else {
      const auto& sf = frames[static_cast<std::size_t>(seg.to_frame)];
      a.frame.kind = FrameSpec::Kind::kTransfer;
      a.frame.from = pf.ref;
      a.frame.to = sf.ref;
      a.frame.from_hull_m = pf.d_max_m;
      a.frame.to_hull_m = sf.d_max_m;
      a.frame.transfer = opt.transfer;
      if (opt.transfer == TransferRepresentation::kPaper) {
        frame = TransferFrame(frame_pose(seg.frame).position, pf.d_max_m,
                              frame_pose(seg.to_frame).position, sf.d_max_m);
      } else {
        // Exit and entry: the first sample of the segment and the first of the next, each in
        // the rigid frame of its object; the frame and L are built exactly as in a new scene.
        const std::size_t entry = std::min(seg.end, n - 1);
        a.frame.exit =
            Frame::FromPose(frame_pose(seg.frame)).ToFrame(demo.samples[seg.begin].pose).position;
        a.frame.entry =
            Frame::FromPose(frame_pose(seg.to_frame)).ToFrame(demo.samples[entry].pose).position;
        auto pose_of = [&](const std::string& ref) {
          return frame_pose(ref == pf.ref ? seg.frame : seg.to_frame);
        };
        a.frame.length_m = ProgressLength(a.frame, pose_of);
        frame = robosched::BuildFrame(a.frame, pose_of);
      }
    }
    // The action's samples: its own plus the first of the next segment (continuity).
    const std::size_t last = std::min(seg.end, n - 1);
    const double t0 = demo.samples[seg.begin].t_s;
    for (std::size_t j = seg.begin; j <= last; ++j) {
      TrajectorySample s;
      s.t_s = demo.samples[j].t_s - t0;
      s.pose = frame.ToFrame(demo.samples[j].pose);
      s.gripper = demo.samples[j].gripper;
      a.segment.samples.push_back(s);
    }
    while (cmd_index < commands.size() && commands[cmd_index].sample < seg.end) {
      const auto& c = commands[cmd_index++];
      a.tools.push_back({c.sample - seg.begin, c.kind, c.object});
    }
    builder.AddTransition(std::move(tr));
  }
  out.behavior = std::move(builder).Build();
  return out;
}

Behavior LearnBehavior(const Trajectory& demo, const Scene& scene, const std::string& name,
                       TransferRepresentation transfer) {
  LearnOptions opt;
  opt.name = name;
  opt.transfer = transfer;
  return Learn(demo, scene, opt).behavior;
}

Behavior LearnTask(const std::string& task_dir, const std::string& name,
                   TransferRepresentation transfer) {
  const Trajectory demo = LoadTrajectoryCsv(task_dir + "/demo.csv");
  const Scene scene = LoadScene(task_dir + "/scene.yaml");
  return LearnBehavior(demo, scene, name, transfer);
}

std::string DescribeSegments(const LearnedDemonstration& learned, const Trajectory& demo) {
  std::string out;
  const auto& frames = learned.frames;
  for (std::size_t k = 0; k < learned.segmentation.segments.size(); ++k) {
    const Segment& s = learned.segmentation.segments[k];
    const std::string& from = frames[static_cast<std::size_t>(s.frame)].ref;
    const std::string what =
        s.kind == Segment::Kind::kObject
            ? fmt::format("object frame f{} ({})", s.frame, from)
            : fmt::format("transfer frame f{} -> f{} ({} -> {})", s.frame, s.to_frame, from,
                          frames[static_cast<std::size_t>(s.to_frame)].ref);
    const auto& tr = learned.behavior.transitions()[k];
    std::vector<std::string> objs;
    for (const auto& c : tr.conditions) {
      if (c.ref != kArmRef && c.ref != kGripperRef) objs.push_back(c.ref);
    }
    std::string tools;
    for (const auto& t : tr.action.tools) {
      tools += t.kind == ToolCommand::Kind::kClose
                   ? fmt::format(" close({})@{}", t.object, s.begin + t.sample)
                   : fmt::format(" open@{}", s.begin + t.sample);
    }
    out += fmt::format(
        "segment {:2}: samples [{:5}, {:5}) t [{:7.3f}, {:7.3f}] s  {:<40} objects: {}{}\n", k,
        s.begin, s.end, demo.samples[s.begin].t_s, demo.samples[s.end - 1].t_s, what,
        objs.empty() ? "-" : fmt::format("{}", fmt::join(objs, ", ")), tools);
  }
  return out;
}

}  // namespace robosched::learning
