// The scenario option `deploy: fixed_row | nearest_free` through the simulator: the shipped
// example with two deploy areas on opposite sides of the table, the trace naming every
// deposit's slot, the motion records (what `validate` checks) agreeing with the trace, and the
// parse errors.
#include <gtest/gtest.h>

#include <map>
#include <regex>

#include "robosched/scheduler/policy.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::ScenarioFromText;

Scenario Example() {
  return LoadScenario(
      (testing::SourceDir() / "experiments/scenarios/examples/03_two_deploy_areas.yaml").string());
}

struct Deposit {
  std::string object, area;
  int slot = 0;
  SimTime time;
};

/// Every `deploy` event of the trace: "cube_red_1 -> deploy_red[1] (12.3 s)".
std::vector<Deposit> Deposits(const RunResult& r) {
  static const std::regex kDeploy(R"(^(\S+) -> (\S+)\[(\d+)\])");
  std::vector<Deposit> out;
  for (const auto& e : r.trace) {
    if (e.event != "deploy") continue;
    std::smatch m;
    EXPECT_TRUE(std::regex_search(e.detail, m, kDeploy)) << e.detail;
    if (m.empty()) continue;
    out.push_back({m[1], m[2], std::stoi(m[3]), e.time});
  }
  return out;
}

TEST(DeployPolicy, OptionIsReadAndDefaultsToFixedRow) {
  EXPECT_EQ(ScenarioFromText("jobs:\n  - {id: A, burst_s: 1}\n").deploy, DeployPolicy::kFixedRow);
  EXPECT_EQ(ScenarioFromText("jobs:\n  - {id: A, burst_s: 1}\ndeploy: nearest_free\n").deploy,
            DeployPolicy::kNearestFree);
  EXPECT_EQ(ScenarioFromText("jobs:\n  - {id: A, burst_s: 1}\ndeploy: fixed_row\n").deploy,
            DeployPolicy::kFixedRow);
  EXPECT_EQ(Example().deploy, DeployPolicy::kNearestFree);
}

TEST(DeployPolicy, ABadValueNamesTheLineAndTheAcceptedNames) {
  for (const char* bad : {"nearest", "Nearest_Free", "[fixed_row]"}) {
    SCOPED_TRACE(bad);
    try {
      (void)ScenarioFromText(std::string("jobs:\n  - {id: A, burst_s: 1}\ndeploy: ") + bad + "\n");
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("test.yaml:3"), std::string::npos) << what;
      EXPECT_NE(what.find("'deploy'"), std::string::npos) << what;
      if (std::string(bad) != "[fixed_row]") {
        EXPECT_NE(what.find("expected fixed_row or nearest_free, got"), std::string::npos) << what;
      }
    }
  }
}

/// The first context switch that deposits an object.
const ContextSwitch* FirstDeposit(const RunResult& r) {
  for (const auto& sw : r.switches) {
    if (sw.deploy > SimTime::Zero()) return &sw;
  }
  return nullptr;
}

TEST(DeployPolicy, NearestFreeUsesBothAreasOnOppositeSides) {
  const RunResult r = testing::RunScenario(Example(), /*trace=*/true);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  std::map<std::string, int> per_area;
  for (const auto& d : Deposits(r)) ++per_area[d.area];
  EXPECT_EQ(per_area.size(), 2u);  // deploy_red and deploy_blue, nothing else
  EXPECT_GT(per_area["deploy_red"], 0);
  EXPECT_GT(per_area["deploy_blue"], 0);
}

TEST(DeployPolicy, FixedRowTakesTheFirstFreeSlotInRowOrder) {
  Scenario sc = Example();
  sc.deploy = DeployPolicy::kFixedRow;
  const RunResult fixed = testing::RunScenario(sc, /*trace=*/true);
  ASSERT_EQ(fixed.outcome, RunOutcome::kCompleted);
  const auto deposits = Deposits(fixed);
  ASSERT_FALSE(deposits.empty());
  // Replay the trace: every deposit takes the first free slot of deploy_red[0], deploy_red[1],
  // deploy_blue[0], deploy_blue[1]; a regrasp frees its slot.
  static const std::regex kRegrasp(R"(^(\S+) from (\S+)\[(\d+)\])");
  const std::vector<std::string> row = {"deploy_red[0]", "deploy_red[1]", "deploy_blue[0]",
                                        "deploy_blue[1]"};
  std::map<std::string, bool> taken;
  int to_blue = 0;
  for (const auto& e : fixed.trace) {
    std::smatch m;
    if (e.event == "regrasp" && std::regex_search(e.detail, m, kRegrasp)) {
      taken[std::string(m[2]) + "[" + std::string(m[3]) + "]"] = false;
    } else if (e.event == "deploy") {
      const std::string slot = e.detail.substr(e.detail.find(" -> ") + 4,
                                               e.detail.find(" (") - e.detail.find(" -> ") - 4);
      std::string first_free;
      for (const auto& k : row) {
        if (!taken[k]) {
          first_free = k;
          break;
        }
      }
      EXPECT_EQ(slot, first_free) << e.time.seconds();
      taken[slot] = true;
      to_blue += slot.rfind("deploy_blue", 0) == 0;
    }
  }
  EXPECT_LT(to_blue, static_cast<int>(deposits.size()));
  const RunResult nearest = testing::RunScenario(Example(), /*trace=*/true);
  ASSERT_EQ(nearest.outcome, RunOutcome::kCompleted);
  EXPECT_NE(Deposits(nearest).front().area, deposits.front().area);
  // Both runs are the same up to the first deposit; there nearest_free's switch is the shorter
  // (it minimises the deposit move plus the move on, the rest of the switch does not change).
  const ContextSwitch* f = FirstDeposit(fixed);
  const ContextSwitch* n = FirstDeposit(nearest);
  ASSERT_TRUE(f && n);
  EXPECT_EQ(f->time, n->time);
  EXPECT_EQ(f->to, n->to);
  EXPECT_LT(n->deploy + n->regrasp + n->restore, f->deploy + f->regrasp + f->restore);
  // On this layout the whole run is shorter too (2,530 s against 3,014 s).
  EXPECT_LT(nearest.switch_motion, fixed.switch_motion);
}

// `validate` simulates with motion records; its deploy moves must end where the run's trace says
// the deposits went (same rule, same slots).
TEST(DeployPolicy, MotionRecordsAgreeWithTheTrace) {
  const Scenario sc = Example();
  const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
  SimOptions traced;
  traced.record_trace = true;
  const RunResult run = Simulate(sc, *policy, traced);
  SimOptions recorded;
  recorded.record_motions = true;
  const RunResult validated = Simulate(sc, *policy, recorded);
  const auto deposits = Deposits(run);
  std::vector<const MotionRecord*> moves;
  for (const auto& m : validated.motions) {
    if (m.kind == MotionKind::kDeploy) moves.push_back(&m);
  }
  ASSERT_EQ(moves.size(), deposits.size());
  std::map<std::string, const DeployArea*> areas;
  for (const auto& a : sc.deploy_areas) areas[a.id] = &a;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(moves[i]->start, deposits[i].time);
    ASSERT_FALSE(moves[i]->tools.empty());
    const auto& release = moves[i]->tools.back();
    EXPECT_FALSE(release.close);
    EXPECT_EQ(release.object, deposits[i].object);
    // The object rests at the slot pose (no stacking, no surface): TCP pose times the offset.
    const Pose object = moves[i]->poses.back() * release.offset;
    const Pose slot = areas.at(deposits[i].area)->SlotPose(deposits[i].slot);
    EXPECT_LT(TranslationDistance(object, slot), 1e-9);
    EXPECT_LT(RotationDistance(object, slot), 1e-9);
  }
}

}  // namespace
}  // namespace robosched
