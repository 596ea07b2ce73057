// Behavior files: parsing, round trip through SaveBehavior and errors naming file/line/field.

#include "robosched/behaviors/behavior_io.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../support/test_support.hpp"

namespace robosched {
namespace {

using testing::SourceDir;

// Two states, one transition in an object frame with a close command.
const char* kSmall = R"(behavior: small
states: [start, done]
initial: start
final: [done]
transitions:
  - from: start
    to: done
    conditions:
      - {ref: part, type: cube, features: {color: red, mass: {min: 0.1, max: 0.5}, size: {one_of: [s, m]}}, applied: {small: {at_most: 0}, prep: {at_least: 1}}}
      - {ref: arm, type: arm}
    action:
      frame: {kind: object, object: part}
      samples:
        - [0.0, 0.0, 0.0, 0.1, 1, 0, 0, 0, 0]
        - [0.5, 0.0, 0.0, 0.0, 1, 0, 0, 0, 1]
      tools:
        - {sample: 1, command: close, object: part}
)";

TEST(BehaviorIo, ParsesStatesConditionsAndAction) {
  const Behavior b = ParseBehavior(kSmall, "small.yaml");
  EXPECT_EQ(b.name(), "small");
  ASSERT_EQ(b.states().size(), 2u);
  EXPECT_EQ(b.initial_state(), 0u);
  EXPECT_TRUE(b.IsFinal(1));
  EXPECT_FALSE(b.IsFinal(0));
  ASSERT_EQ(b.transitions().size(), 1u);
  const Transition& t = b.transitions()[0];
  ASSERT_EQ(t.conditions.size(), 2u);
  const Condition& part = t.conditions[0];
  EXPECT_EQ(part.ref, "part");
  ASSERT_EQ(part.features.size(), 3u);
  ASSERT_EQ(part.applied.size(), 2u);
  Resource r;
  r.type = "cube";
  r.features = {{"color", std::string("red")}, {"mass", 0.2}, {"size", std::string("m")}};
  r.applied = {{"prep", 1}};
  EXPECT_TRUE(Match(part, r));
  r.applied["small"] = 1;
  EXPECT_FALSE(Match(part, r));
  EXPECT_EQ(t.action.frame.kind, FrameSpec::Kind::kObject);
  EXPECT_EQ(t.action.frame.from, "part");
  ASSERT_EQ(t.action.segment.size(), 2u);
  EXPECT_DOUBLE_EQ(t.action.segment.Duration(), 0.5);
  EXPECT_DOUBLE_EQ(t.action.segment.PathLength(), 0.1);
  ASSERT_EQ(t.action.tools.size(), 1u);
  EXPECT_EQ(t.action.tools[0].kind, ToolCommand::Kind::kClose);
  EXPECT_EQ(t.action.tools[0].object, "part");
  EXPECT_EQ(&b.StartConditions(), &b.transitions()[0].conditions);
}

void ExpectSameBehavior(const Behavior& a, const Behavior& b) {
  EXPECT_EQ(a.name(), b.name());
  EXPECT_EQ(a.states(), b.states());
  EXPECT_EQ(a.initial_state(), b.initial_state());
  ASSERT_EQ(a.transitions().size(), b.transitions().size());
  for (std::size_t i = 0; i < a.transitions().size(); ++i) {
    const Transition& x = a.transitions()[i];
    const Transition& y = b.transitions()[i];
    EXPECT_EQ(x.from, y.from);
    EXPECT_EQ(x.to, y.to);
    ASSERT_EQ(x.conditions.size(), y.conditions.size());
    for (std::size_t c = 0; c < x.conditions.size(); ++c) {
      EXPECT_EQ(x.conditions[c].ref, y.conditions[c].ref);
      EXPECT_TRUE(x.conditions[c].SameRequirements(y.conditions[c]))
          << "transition " << i << " cond " << c;
    }
    EXPECT_EQ(x.action.frame.kind, y.action.frame.kind);
    EXPECT_EQ(x.action.frame.from, y.action.frame.from);
    EXPECT_EQ(x.action.frame.to, y.action.frame.to);
    EXPECT_EQ(x.action.frame.from_hull_m, y.action.frame.from_hull_m);
    EXPECT_EQ(x.action.frame.to_hull_m, y.action.frame.to_hull_m);
    EXPECT_EQ(x.action.fixed_duration_s, y.action.fixed_duration_s);
    ASSERT_EQ(x.action.segment.size(), y.action.segment.size());
    for (std::size_t k = 0; k < x.action.segment.size(); ++k) {
      const auto& s = x.action.segment.samples[k];
      const auto& u = y.action.segment.samples[k];
      EXPECT_EQ(s.t_s, u.t_s);
      EXPECT_EQ(s.pose.position, u.pose.position);
      EXPECT_EQ(s.pose.orientation.coeffs(), u.pose.orientation.coeffs());
      EXPECT_EQ(s.gripper, u.gripper);
    }
    ASSERT_EQ(x.action.tools.size(), y.action.tools.size());
    for (std::size_t k = 0; k < x.action.tools.size(); ++k) {
      EXPECT_EQ(x.action.tools[k].sample, y.action.tools[k].sample);
      EXPECT_EQ(x.action.tools[k].kind, y.action.tools[k].kind);
      EXPECT_EQ(x.action.tools[k].object, y.action.tools[k].object);
    }
  }
}

TEST(BehaviorIo, UnstablePlacementPolicyParsesDefaultsAndRoundTrips) {
  const Behavior plain = ParseBehavior(kSmall, "small.yaml");
  EXPECT_EQ(plain.placement_policy().on_unstable, UnstablePlacementPolicy::kFail);
  EXPECT_EQ(plain.placement_policy().max_retries, 0);
  EXPECT_EQ(SaveBehavior(plain).find("on_unstable_placement"), std::string::npos);
  const std::string body = std::string(kSmall).substr(std::string("behavior: small\n").size());
  const Behavior retry1 =
      ParseBehavior("behavior: r\non_unstable_placement: retry\n" + body, "r.yaml");
  EXPECT_EQ(retry1.placement_policy().on_unstable, UnstablePlacementPolicy::kRetry);
  EXPECT_EQ(retry1.placement_policy().max_retries, 1);
  const Behavior retry3 =
      ParseBehavior("behavior: r\non_unstable_placement: retry\nmax_retries: 3\n" + body, "r.yaml");
  EXPECT_EQ(retry3.placement_policy().max_retries, 3);
  const Behavior again = ParseBehavior(SaveBehavior(retry3), "saved.yaml");
  EXPECT_EQ(again.placement_policy().on_unstable, UnstablePlacementPolicy::kRetry);
  EXPECT_EQ(again.placement_policy().max_retries, 3);
  const Behavior cont =
      ParseBehavior("behavior: c\non_unstable_placement: continue\n" + body, "c.yaml");
  EXPECT_EQ(cont.placement_policy().on_unstable, UnstablePlacementPolicy::kContinue);
  EXPECT_EQ(ParseBehavior(SaveBehavior(cont), "saved.yaml").placement_policy().on_unstable,
            UnstablePlacementPolicy::kContinue);
  // Built in code, the policy is checked too.
  BehaviorBuilder b("bad");
  b.AddState("a");
  b.AddState("b", true);
  Transition t;
  t.to = 1;
  t.action.fixed_duration_s = 1.0;
  b.AddTransition(t);
  b.SetPlacementPolicy({UnstablePlacementPolicy::kRetry, 0});
  EXPECT_THROW((void)std::move(b).Build(), std::invalid_argument);
}

TEST(BehaviorIo, SaveThenParseReproducesTheBehavior) {
  const Behavior a = ParseBehavior(kSmall, "small.yaml");
  ExpectSameBehavior(a, ParseBehavior(SaveBehavior(a), "saved.yaml"));
}

TEST(BehaviorIo, ShippedBehaviorsLoadAndRoundTrip) {
  for (const char* name : {"pick_red", "pick_green", "pick_blue"}) {
    SCOPED_TRACE(name);
    const auto path = SourceDir() / "experiments" / "behaviors" / (std::string(name) + ".yaml");
    const Behavior b = LoadBehavior(path.string());
    EXPECT_EQ(b.name(), name);
    EXPECT_EQ(b.Validate(), "");
    ASSERT_EQ(b.transitions().size(), 4u);
    // Learned pick-and-place behaviors must not pick a finished object again.
    bool fresh_only = false;
    for (const auto& c : b.StartConditions()) {
      for (const auto& a : c.applied)
        fresh_only = fresh_only || (a.behavior == name && a.at_most == 0);
    }
    EXPECT_TRUE(fresh_only);
    ExpectSameBehavior(b, ParseBehavior(SaveBehavior(b), "saved.yaml"));
  }
}

TEST(BehaviorIo, AbstractActionRoundTrips) {
  const char* text = R"(behavior: job
states: [a, b]
initial: a
final: b
transitions:
  - {from: a, to: b, conditions: [{type: arm}], action: {duration_s: 2.5}}
)";
  const Behavior b = ParseBehavior(text, "job.yaml");
  ASSERT_TRUE(b.transitions()[0].action.IsAbstract());
  EXPECT_EQ(*b.transitions()[0].action.fixed_duration_s, 2.5);
  ExpectSameBehavior(b, ParseBehavior(SaveBehavior(b), "saved.yaml"));
}

struct BadCase {
  const char* what;
  std::string text;
  int line;
  std::string field;
  std::string message_part;
};

std::string WithTransition(const std::string& transition_lines) {
  return std::string(
             "behavior: bad\nstates: [start, done]\ninitial: start\nfinal: "
             "[done]\ntransitions:\n") +
         transition_lines;
}

TEST(BehaviorIo, BadInputNamesFileLineAndField) {
  const std::vector<BadCase> cases = {
      {"unknown top-level field",
       "behavior: x\nstates: [a, b]\ninitial: a\nfinal: b\ncolour: red\ntransitions: []\n", 5,
       "colour", "unknown field"},
      {"unknown field in a transition",
       WithTransition("  - from: start\n    to: done\n    speed: 3\n    conditions: []\n    "
                      "action: {duration_s: 1}\n"),
       8, "transitions[0].speed", "unknown field"},
      {"unknown state name",
       WithTransition(
           "  - from: start\n    to: nowhere\n    conditions: []\n    action: {duration_s: 1}\n"),
       7, "transitions[0].to", "unknown state 'nowhere'"},
      {"states of the wrong type",
       "behavior: x\nstates: 3\ninitial: a\nfinal: b\ntransitions: []\n", 2, "states",
       "expected a list"},
      {"duration of the wrong type",
       WithTransition(
           "  - from: start\n    to: done\n    conditions: []\n    action: {duration_s: soon}\n"),
       9, "transitions[0].action.duration_s", "expected a number"},
      {"NaN duration",
       WithTransition(
           "  - from: start\n    to: done\n    conditions: []\n    action: {duration_s: .nan}\n"),
       9, "transitions[0].action.duration_s", "finite"},
      {"negative duration",
       WithTransition(
           "  - from: start\n    to: done\n    conditions: []\n    action: {duration_s: -2}\n"),
       9, "transitions[0].action.duration_s", ">= 0"},
      {"frame ref not a condition ref",
       WithTransition(
           "  - from: start\n    to: done\n    conditions:\n      - {ref: part, type: cube}\n"
           "    action:\n      frame: {kind: object, object: ghost}\n"
           "      samples:\n        - [0, 0, 0, 0, 1, 0, 0, 0, 0]\n"),
       11, "transitions[0].action.frame", "'ghost' is not the ref of a condition"},
      {"transfer frame 'to' not a condition ref",
       WithTransition(
           "  - from: start\n    to: done\n    conditions:\n      - {ref: part, type: cube}\n"
           "    action:\n      frame: {kind: transfer, from: part, to: bin}\n"
           "      samples:\n        - [0, 0, 0, 0, 1, 0, 0, 0, 0]\n"),
       11, "transitions[0].action.frame.to", "'bin' is not the ref"},
      {"unknown field in a condition",
       WithTransition(
           "  - from: start\n    to: done\n    conditions:\n      - {type: cube, colour: red}\n"
           "    action: {duration_s: 1}\n"),
       9, "transitions[0].conditions[0].colour", "unknown field"},
      {"sample with NaN",
       WithTransition("  - from: start\n    to: done\n    conditions: [{ref: p, type: cube}]\n"
                      "    action:\n      frame: {kind: world}\n      samples:\n"
                      "        - [0, .nan, 0, 0, 1, 0, 0, 0, 0]\n"),
       12, "transitions[0].action.samples[0] (t, x, y, z, qw, qx, qy, qz, gripper)[1]", "finite"},
      {"missing required field", "behavior: x\nstates: [a, b]\nfinal: b\ntransitions: []\n", 1,
       "initial", "missing required field"},
      {"unknown unstable-placement policy",
       "behavior: x\nstates: [a, b]\ninitial: a\nfinal: b\non_unstable_placement: ignore\n"
       "transitions: []\n",
       5, "on_unstable_placement", "expected fail, retry or continue, got 'ignore'"},
      {"max_retries without retry",
       "behavior: x\nstates: [a, b]\ninitial: a\nfinal: b\non_unstable_placement: fail\n"
       "max_retries: 2\ntransitions: []\n",
       6, "max_retries", "only allowed with on_unstable_placement: retry"},
      {"max_retries below 1",
       "behavior: x\nstates: [a, b]\ninitial: a\nfinal: b\non_unstable_placement: retry\n"
       "max_retries: 0\ntransitions: []\n",
       6, "max_retries", "expected at least 1"},
      {"max_retries not an integer",
       "behavior: x\nstates: [a, b]\ninitial: a\nfinal: b\non_unstable_placement: retry\n"
       "max_retries: often\ntransitions: []\n",
       6, "max_retries", "expected a number"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      (void)ParseBehavior(c.text, "bad.yaml");
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.yaml");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.field(), c.field) << e.what();
      const std::string what = e.what();
      EXPECT_NE(what.find(c.message_part), std::string::npos) << what;
      EXPECT_NE(what.find("bad.yaml:" + std::to_string(c.line)), std::string::npos) << what;
    }
  }
}

TEST(BehaviorIo, MissingFileIsAnInputError) {
  try {
    (void)LoadBehavior("/nonexistent/robosched/behavior.yaml");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/robosched/behavior.yaml");
  }
}

}  // namespace
}  // namespace robosched
