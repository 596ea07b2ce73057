#include "robosched/sim/engine/switch_planner.hpp"

namespace robosched::engine {

SwitchPlan ContextSwitchPlanner::Plan(const SwitchRequest& request) const {
  SwitchPlan plan;
  Pose tcp = request.tcp;
  if (trajectories_) plan.samples.push_back({0, tcp});
  if (const auto& d = request.deposit) {
    plan.drop = d->object_pose * d->grasp_offset.Inverse();
    const SimTime move = motion_.MoveDuration(tcp, plan.drop);
    const SimTime release = SimTime::Seconds(limits_.release_s);
    plan.deploy = move + release;
    plan.moves.push_back({MotionKind::kDeploy, d->owner, tcp, plan.drop, SimTime::Zero(), move,
                          release, PlannedMove::Tool{false, d->object, d->grasp_offset},
                          d->contacts});
    if (trajectories_) {
      plan.samples.push_back({move.ns(), plan.drop});
      plan.samples.push_back({plan.deploy.ns(), plan.drop});
      plan.steps.push_back({plan.deploy.ns(), plan.samples.size() - 2, false, d->object});
    }
    tcp = plan.drop;
  }
  if (const auto& g = request.regrasp) {
    plan.grasp = g->object_pose * g->offset.Inverse();
    const SimTime move = motion_.MoveDuration(tcp, plan.grasp);
    const SimTime close = SimTime::Seconds(limits_.grasp_s);
    plan.regrasp = move + close;
    plan.moves.push_back({MotionKind::kRegrasp,
                          g->process,
                          tcp,
                          plan.grasp,
                          plan.deploy,
                          move,
                          close,
                          PlannedMove::Tool{true, g->object, g->offset},
                          {g->object}});
    if (trajectories_) {
      plan.samples.push_back({(plan.deploy + move).ns(), plan.grasp});
      plan.samples.push_back({(plan.deploy + plan.regrasp).ns(), plan.grasp});
      plan.steps.push_back(
          {(plan.deploy + plan.regrasp).ns(), plan.samples.size() - 2, true, g->object});
    }
    tcp = plan.grasp;
  }
  plan.end = request.target ? *request.target : tcp;
  plan.restore = motion_.MoveDuration(tcp, plan.end);
  if (plan.restore > SimTime::Zero()) {
    plan.moves.push_back({request.last_kind,
                          request.process,
                          tcp,
                          plan.end,
                          plan.deploy + plan.regrasp,
                          plan.restore,
                          SimTime::Zero(),
                          std::nullopt,
                          {}});
  }
  if (trajectories_) plan.samples.push_back({plan.total().ns(), plan.end});
  return plan;
}

}  // namespace robosched::engine
