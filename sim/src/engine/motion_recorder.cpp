#include "robosched/sim/engine/motion_recorder.hpp"

#include <algorithm>

namespace robosched::engine {

MotionRecord& MotionRecorder::Start(ProcessId p, MotionKind kind) {
  MotionRecord m;
  m.process = p == kNoProcess ? "" : kernel_.process(p).name;
  m.kind = kind;
  if (world_.held()) {
    m.held = kernel_.resources()[*world_.held()].id;
    m.held_offset = world_.grasp_offset();
  }
  m.world = world_.World();
  motions_.push_back(std::move(m));
  return motions_.back();
}

void MotionRecorder::OnMove(const PlannedMove& move, SimTime plan_start) {
  MotionRecord& m = Start(move.process, move.kind);
  const SimTime start = plan_start + move.start;
  m.start = start;
  m.end = start + move.move + move.dwell;
  m.times = {start, start + move.move};
  m.poses = {move.from, move.to};
  m.contacts = move.contacts;
  if (move.tool)
    m.tools.push_back({m.end, 1, move.tool->close, move.tool->object, move.tool->offset});
}

void MotionRecorder::OnTaskBegin(ProcessId p, std::int64_t from_ns, SimTime start) {
  const auto& tr = kernel_.behavior_of(p).transitions()[*kernel_.process(p).current_transition];
  const bool transfer = tr.action.frame.kind == FrameSpec::Kind::kTransfer;
  MotionRecord& m = Start(p, transfer ? MotionKind::kTransfer : MotionKind::kTask);
  for (const std::string* ref : {&tr.action.frame.from, &tr.action.frame.to}) {
    if (ref->empty()) continue;
    if (auto r = kernel_.Bound(p, *ref)) m.contacts.push_back(kernel_.resources()[*r].id);
  }
  piece_start_ = start;
  piece_from_ = from_ns;
  piece_open_ = true;
}

void MotionRecorder::OnTool(std::int64_t at_ns, bool close, const std::string& object) {
  if (!piece_open_) return;
  motions_.back().tools.push_back({piece_start_ + SimTime::Nanoseconds(at_ns - piece_from_), 0,
                                   close, object, world_.grasp_offset()});
}

void MotionRecorder::OnTaskEnd(ProcessId /*p*/, const TimedPath& path, std::int64_t to_ns,
                               const Pose& tcp) {
  if (!piece_open_) return;
  piece_open_ = false;
  MotionRecord& m = motions_.back();
  const SimTime base = piece_start_ - SimTime::Nanoseconds(piece_from_);
  m.start = piece_start_;
  m.end = base + SimTime::Nanoseconds(to_ns);
  if (path.abstract) {
    m.times = {m.start, m.end};
    m.poses = {tcp, tcp};
  } else {
    m.times.push_back(m.start);
    m.poses.push_back(path.PoseAt(piece_from_));
    for (std::size_t k = 0; k < path.poses.size(); ++k) {
      if (path.arrive[k] <= piece_from_ || path.arrive[k] > to_ns) continue;
      m.times.push_back(base + SimTime::Nanoseconds(path.arrive[k]));
      m.poses.push_back(path.poses[k]);
    }
    if (m.times.back() < m.end) {
      m.times.push_back(m.end);
      m.poses.push_back(path.PoseAt(to_ns));
    }
    if (m.poses.size() < 2) {
      m.times.push_back(m.end);
      m.poses.push_back(m.poses.back());
    }
  }
  for (auto& t : m.tools) {
    const auto it = std::upper_bound(m.times.begin(), m.times.end(), t.time);
    t.after_pose = it == m.times.begin() ? 0 : static_cast<std::size_t>(it - m.times.begin()) - 1;
  }
}

}  // namespace robosched::engine
