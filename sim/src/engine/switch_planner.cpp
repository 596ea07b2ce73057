#include "robosched/sim/engine/switch_planner.hpp"

#include <algorithm>
#include <cmath>

namespace robosched::engine {
namespace {

/// Interior samples of each acceleration and deceleration ramp of an accelerated free move.
constexpr int kRampSamples = 4;

}  // namespace

void ContextSwitchPlanner::AppendMove(SwitchPlan& plan, SimTime start, SimTime move,
                                      const Pose& from, const Pose& to) const {
  const std::int64_t end = (start + move).ns();
  if (limits_.accelerated() && move > SimTime::Zero()) {
    // The robot follows the move's time law: samples through both ramps (the cruise between
    // them is at constant speed, so linear between its ends).
    const RestToRestLaw law = FreeMoveLaw(limits_, from, to).StretchedTo(move.seconds());
    if (law.accel > 0.0) {
      std::vector<double> times;
      for (int k = 1; k <= kRampSamples + 1; ++k)
        times.push_back(law.ramp_s * k / (kRampSamples + 1));
      for (int k = kRampSamples; k >= 0; --k)
        times.push_back(law.duration_s - law.ramp_s * k / (kRampSamples + 1));
      std::int64_t last = start.ns();
      for (const double t : times) {
        const std::int64_t ns = start.ns() + std::llround(t * 1e9);
        if (ns <= last || ns >= end) continue;
        plan.samples.push_back({ns, Interpolate(from, to, law.FractionAt(t))});
        last = ns;
      }
    }
  }
  plan.samples.push_back({end, to});
}

SwitchPlan ContextSwitchPlanner::Plan(const SwitchRequest& request) const {
  SwitchPlan plan;
  Pose tcp = request.tcp;
  if (trajectories_) plan.samples.push_back({0, tcp});
  if ((request.deposit || request.regrasp) && request.last_kind == MotionKind::kRestore &&
      limits_.switch_overhead_s > 0.0) {
    // The robot stops, settles and replans where it is before the switch's moves.
    plan.overhead = SimTime::Seconds(limits_.switch_overhead_s);
    if (trajectories_) plan.samples.push_back({plan.overhead.ns(), tcp});
  }
  if (const auto& d = request.deposit) {
    plan.drop = d->object_pose * d->grasp_offset.Inverse();
    const SimTime move = motion_.MoveDuration(tcp, plan.drop);
    const SimTime release = SimTime::Seconds(limits_.release_s);
    plan.deploy = move + release;
    plan.moves.push_back({MotionKind::kDeploy, d->owner, tcp, plan.drop, plan.overhead, move,
                          release, PlannedMove::Tool{false, d->object, d->grasp_offset},
                          d->contacts});
    if (trajectories_) {
      AppendMove(plan, plan.overhead, move, tcp, plan.drop);
      plan.samples.push_back({(plan.overhead + plan.deploy).ns(), plan.drop});
      plan.steps.push_back(
          {(plan.overhead + plan.deploy).ns(), plan.samples.size() - 2, false, d->object});
    }
    tcp = plan.drop;
  }
  if (const auto& g = request.regrasp) {
    plan.grasp = g->object_pose * g->offset.Inverse();
    const SimTime start = plan.overhead + plan.deploy;
    const SimTime move = motion_.MoveDuration(tcp, plan.grasp);
    const SimTime close = SimTime::Seconds(limits_.grasp_s);
    plan.regrasp = move + close;
    plan.moves.push_back({MotionKind::kRegrasp,
                          g->process,
                          tcp,
                          plan.grasp,
                          start,
                          move,
                          close,
                          PlannedMove::Tool{true, g->object, g->offset},
                          {g->object}});
    if (trajectories_) {
      AppendMove(plan, start, move, tcp, plan.grasp);
      plan.samples.push_back({(start + plan.regrasp).ns(), plan.grasp});
      plan.steps.push_back({(start + plan.regrasp).ns(), plan.samples.size() - 2, true, g->object});
    }
    tcp = plan.grasp;
  }
  plan.end = request.target ? *request.target : tcp;
  plan.restore = motion_.MoveDuration(tcp, plan.end);
  const SimTime start = plan.overhead + plan.deploy + plan.regrasp;
  if (plan.restore > SimTime::Zero()) {
    plan.moves.push_back(
        LastMove(tcp, plan.end, request.process, request.last_kind, start, plan.restore));
  }
  if (trajectories_) AppendMove(plan, start, plan.restore, tcp, plan.end);
  return plan;
}

}  // namespace robosched::engine
