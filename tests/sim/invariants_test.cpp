// Randomized scenarios run with SimOptions::check_invariants (checked after every event):
// they must complete without InvariantViolation, and their metrics must add up. The random
// source is robosched::Random (std::mt19937_64 with portable transforms), so every platform runs
// the same scenarios.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../support/test_support.hpp"
#include "robosched/common/random.hpp"

namespace robosched {
namespace {

using testing::S;
using testing::SourceDir;

const char* const kPolicies[] = {"ps", "ps-np", "sjf", "srtf", "rr", "fcfs"};

void ExpectConsistentMetrics(const RunResult& r) {
  for (const auto& m : r.processes) {
    SCOPED_TRACE(m.process);
    EXPECT_TRUE(m.finished);
    EXPECT_GE(m.first_active, m.ready);
    EXPECT_GE(m.terminated, m.first_active);
    EXPECT_LE(m.terminated, r.end_time);
    // Every instant of a process's life is in exactly one list.
    EXPECT_EQ(m.flow(), m.ready_total + m.active_total + m.blocked_total);
  }
}

// ---- pick-and-place with the shipped behaviors ---------------------------------------------

Scenario RandomPickPlace(const Scenario& base, Random& rng, int* parts) {
  Scenario s = base;
  s.objects.clear();
  for (const auto& o : base.objects) {
    if (o.resource.type == "bin") s.objects.push_back(o);
  }
  const struct {
    const char* type;
    const char* color;
    double size;
  } kinds[] = {{"cube", "red", 0.05}, {"cylinder", "green", 0.06}, {"box", "blue", 0.05}};
  *parts = 0;
  for (const auto& k : kinds) {
    const int n = rng.UniformInt(0, 3);
    for (int i = 0; i < n; ++i) {
      ScenarioObject o;
      o.resource.id = std::string(k.type) + "_" + k.color + "_" + std::to_string(i);
      o.resource.type = k.type;
      o.resource.size_m = Eigen::Vector3d::Constant(k.size);
      o.resource.features["color"] = std::string(k.color);
      o.resource.pose.position = {rng.Uniform(0.38, 0.62), rng.Uniform(-0.3, 0.3), k.size / 2};
      o.resource.pose.orientation = YawRotation(rng.Uniform(-M_PI / 4, M_PI / 4));
      o.arrival_s = rng.Chance(0.5) ? 0.0 : std::floor(rng.Uniform(0, 300));
      s.objects.push_back(o);
      ++*parts;
    }
  }
  for (auto& b : s.behaviors) {
    b.priority = rng.UniformInt(0, 3);
    b.instance_limit = rng.Chance(0.5) ? 1 : -1;
  }
  s.deploy_areas.clear();
  const int slots = rng.UniformInt(0, 3);  // 0: no deploy area at all (preemption is then refused)
  if (slots > 0) {
    DeployArea a = base.deploy_areas.at(0);
    a.slots = slots;
    s.deploy_areas.push_back(a);
  }
  s.limits.linear_speed_m_per_s = rng.Uniform(0.01, 0.1);
  s.limits.grasp_s = rng.Uniform(0, 3);
  s.limits.release_s = rng.Uniform(0, 3);
  s.scheduler = kPolicies[rng.UniformInt(0, 5)];
  s.quantum_s = std::floor(rng.Uniform(5, 120));
  s.rr_arrival_order =
      rng.Chance(0.5) ? RrArrivalOrder::kBeforePreempted : RrArrivalOrder::kAfterPreempted;
  return s;
}

TEST(Invariants, RandomPickAndPlaceScenariosComplete) {
  const Scenario base =
      LoadScenario((SourceDir() / "experiments/scenarios/paper_setting1.yaml").string());
  Random rng(20240611);
  int runs_with_switches = 0, runs_with_deploys = 0, runs_refused = 0, completed = 0, stuck = 0;
  for (int i = 0; i < 150; ++i) {
    int parts = 0;
    const Scenario sc = RandomPickPlace(base, rng, &parts);
    SCOPED_TRACE("scenario " + std::to_string(i) + " " + sc.scheduler +
                 " q=" + std::to_string(sc.quantum_s));
    const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
    SimOptions opt;
    opt.check_invariants = true;
    opt.record_trace = true;
    RunResult r;
    try {
      r = Simulate(sc, *policy, opt);
    } catch (const InvariantViolation& e) {
      ADD_FAILURE() << "invariant violated: " << e.what();
      continue;
    }
    const int slots = sc.deploy_areas.empty() ? 0 : sc.deploy_areas[0].slots;
    if (r.outcome == RunOutcome::kStuck) {
      // The only way these behaviors can get stuck: a process waits for a bin held by another
      // while its object fills the gripper and every deploy slot is taken.
      ++stuck;
      EXPECT_LT(slots, parts);
      bool gripper_line = false;
      for (const auto& line : r.report)
        gripper_line = gripper_line || line.find("no deploy slot is free") != std::string::npos;
      EXPECT_TRUE(gripper_line);
      continue;
    }
    EXPECT_EQ(r.outcome, RunOutcome::kCompleted);
    ++completed;
    // Each part is picked exactly once: one process per part, never a second one.
    EXPECT_EQ(static_cast<int>(r.processes.size()), parts);
    ExpectConsistentMetrics(r);
    int deploys = 0, regrasps = 0;
    bool refused = false;
    for (const auto& e : r.trace) {
      refused = refused || e.event == "no_deploy_slot";
      deploys += e.event == "deploy" ? 1 : 0;
      regrasps += e.event == "regrasp" ? 1 : 0;
      EXPECT_NE(e.event, "warning") << e.detail;
    }
    EXPECT_EQ(deploys, regrasps);  // every deployed object is fetched again
    runs_with_switches += r.context_switches() > 0 ? 1 : 0;
    runs_with_deploys += deploys > 0 ? 1 : 0;
    runs_refused += refused ? 1 : 0;
  }
  // The generator must exercise the interesting paths.
  EXPECT_GT(runs_with_switches, 60);
  EXPECT_GE(runs_with_deploys, 10);
  EXPECT_GE(runs_refused, 3);
  EXPECT_GT(completed, 120);
  std::printf(
      "%d completed (%d with deploys, %d with a refused preemption), %d stuck for want of a deploy "
      "slot\n",
      completed, runs_with_deploys, runs_refused, stuck);
}

// ---- abstract jobs -------------------------------------------------------------------------

struct Job {
  std::int64_t arrival_ms, burst_ms;
  int priority;
};

std::string Seconds3(std::int64_t ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld.%03lld", static_cast<long long>(ms / 1000),
                static_cast<long long>(ms % 1000));
  return buf;
}

SimTime Ms(std::int64_t ms) { return SimTime::Seconds(static_cast<double>(ms) / 1000.0); }

// Reference schedule of a non-preemptive policy: at each decision the ready job with the
// smallest key, ties by creation order (arrival, then declaration).
std::vector<SimTime> NonPreemptiveStarts(const std::vector<Job>& jobs, const std::string& sched) {
  const std::size_t n = jobs.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return Ms(jobs[a].arrival_ms) < Ms(jobs[b].arrival_ms);
  });
  std::vector<SimTime> start(n);
  std::vector<bool> done(n, false);
  SimTime t = SimTime::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    // If nothing has arrived, idle until the next arrival.
    SimTime next_arrival = SimTime::Max();
    bool any = false;
    for (std::size_t i : order) {
      if (done[i]) continue;
      if (Ms(jobs[i].arrival_ms) <= t) any = true;
      next_arrival = std::min(next_arrival, Ms(jobs[i].arrival_ms));
    }
    if (!any) t = next_arrival;
    std::optional<std::size_t> best;
    for (std::size_t i : order) {  // creation order: the first of equal keys wins
      if (done[i] || Ms(jobs[i].arrival_ms) > t) continue;
      auto key = [&](std::size_t j) -> std::int64_t {
        if (sched == "sjf") return Ms(jobs[j].burst_ms).ns();
        if (sched == "ps-np") return jobs[j].priority;
        return 0;
      };
      if (!best || key(i) < key(*best)) best = i;
    }
    start[*best] = t;
    done[*best] = true;
    t += Ms(jobs[*best].burst_ms);
  }
  return start;
}

TEST(Invariants, RandomJobScenariosAreWorkConservingAndExact) {
  Random rng(77);
  for (int i = 0; i < 300; ++i) {
    std::vector<Job> jobs(static_cast<std::size_t>(rng.UniformInt(1, 8)));
    std::string text = "jobs:\n";
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      jobs[j].arrival_ms =
          rng.Chance(0.3) ? 0 : rng.UniformInt(0, 20) * (rng.Chance(0.5) ? 1000 : 250);
      jobs[j].burst_ms = rng.Chance(0.05) ? 0 : rng.UniformInt(1, 10000);
      jobs[j].priority = rng.UniformInt(-2, 3);
      text += "  - {id: J" + std::to_string(j) + ", arrival_s: " + Seconds3(jobs[j].arrival_ms) +
              ", burst_s: " + Seconds3(jobs[j].burst_ms) +
              ", priority: " + std::to_string(jobs[j].priority) + "}\n";
    }
    const std::string sched = kPolicies[rng.UniformInt(0, 5)];
    text += "scheduler: " + sched + "\nquantum_s: " + Seconds3(rng.UniformInt(100, 5000)) + "\n";
    text += std::string("rr_arrival_order: ") +
            (rng.Chance(0.5) ? "before_preempted" : "after_preempted") + "\n";
    SCOPED_TRACE("scenario " + std::to_string(i) + ":\n" + text);
    RunResult r;
    try {
      r = testing::RunScenario(testing::ScenarioFromText(text));
    } catch (const InvariantViolation& e) {
      ADD_FAILURE() << "invariant violated: " << e.what();
      continue;
    }
    ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
    ASSERT_EQ(r.processes.size(), jobs.size());
    ExpectConsistentMetrics(r);
    // Zero switch cost: each job is active for exactly its burst, and every policy is work
    // conserving, so the last job ends when a FCFS busy-period computation says.
    SimTime t = SimTime::Zero();
    std::vector<std::size_t> by_arrival(jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) by_arrival[j] = j;
    std::stable_sort(by_arrival.begin(), by_arrival.end(), [&](std::size_t a, std::size_t b) {
      return jobs[a].arrival_ms < jobs[b].arrival_ms;
    });
    for (std::size_t j : by_arrival) t = std::max(t, Ms(jobs[j].arrival_ms)) + Ms(jobs[j].burst_ms);
    SimTime last = SimTime::Zero();
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const ProcessMetrics& m = testing::ProcessNamed(r, "J" + std::to_string(j) + "#1");
      EXPECT_EQ(m.ready, Ms(jobs[j].arrival_ms));
      EXPECT_EQ(m.active_total, Ms(jobs[j].burst_ms));
      EXPECT_EQ(m.blocked_total, SimTime::Zero());
      last = std::max(last, m.terminated);
    }
    EXPECT_EQ(last, t);
    EXPECT_EQ(r.switch_motion, SimTime::Zero());
    if (sched == "fcfs" || sched == "sjf" || sched == "ps-np") {
      const auto starts = NonPreemptiveStarts(jobs, sched);
      for (std::size_t j = 0; j < jobs.size(); ++j) {
        const ProcessMetrics& m = testing::ProcessNamed(r, "J" + std::to_string(j) + "#1");
        EXPECT_EQ(m.preemptions, 0);
        EXPECT_EQ(m.first_active, starts[j]) << "J" << j;
        EXPECT_EQ(m.terminated, starts[j] + Ms(jobs[j].burst_ms)) << "J" << j;
        EXPECT_EQ(m.ready_total, m.wait());
      }
    }
  }
}

}  // namespace
}  // namespace robosched
