// Behavior construction from a demonstration and the conventions the scheduler relies on.
#include <gtest/gtest.h>

#include "learning_test_util.hpp"
#include "robosched/behaviors/behavior_io.hpp"
#include "robosched/behaviors/learning/generalization.hpp"
#include "robosched/behaviors/learning/learner.hpp"

namespace robosched::learning {
namespace {

const Condition* Find(const Transition& t, const std::string& ref) {
  for (const auto& c : t.conditions) {
    if (c.ref == ref) return &c;
  }
  return nullptr;
}

TEST(LearningBehavior, FollowsTheSchedulerConventions) {
  const struct {
    const char* task;
    const char* object;
    const char* type;
    const char* color;
    const char* bin;
  } cases[] = {{"pick_red", "cube_red", "cube", "red", "bin_red"},
               {"pick_green", "cylinder_green", "cylinder", "green", "bin_green"},
               {"pick_blue", "box_blue", "box", "blue", "bin_blue"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.task);
    const Behavior b = LearnTask(testing::DemoDir(c.task), c.task);
    EXPECT_EQ(b.name(), c.task);
    ASSERT_EQ(b.transitions().size(), 5u);
    ASSERT_EQ(b.states().size(), 6u);
    EXPECT_TRUE(b.IsFinal(5));
    // Start conditions bind the arm, the gripper, the object and its bin.
    const auto& start = b.StartConditions();
    ASSERT_EQ(start.size(), 4u);
    std::size_t closes = 0, opens = 0;
    for (std::size_t k = 0; k < b.transitions().size(); ++k) {
      const Transition& t = b.transitions()[k];
      SCOPED_TRACE(k);
      ASSERT_NE(Find(t, "arm"), nullptr);
      EXPECT_EQ(Find(t, "arm")->type, "arm");
      ASSERT_NE(Find(t, "gripper"), nullptr);
      EXPECT_EQ(Find(t, "gripper")->type, "gripper");
      EXPECT_EQ(t.action.segment.samples.front().t_s, 0.0);
      if (const Condition* o = Find(t, c.object)) {
        EXPECT_EQ(o->type, c.type);
        ASSERT_EQ(o->features.size(), 1u);
        EXPECT_EQ(o->features[0].name, "color");
        EXPECT_EQ(std::get<std::string>(o->features[0].value), c.color);
        ASSERT_EQ(o->applied.size(), 1u);  // the grasped object is not picked again
        EXPECT_EQ(o->applied[0].behavior, c.task);
        EXPECT_EQ(o->applied[0].at_most, 0);
      }
      if (const Condition* bin = Find(t, c.bin)) {
        EXPECT_EQ(bin->type, "bin");
        EXPECT_TRUE(bin->applied.empty());
      }
      for (const auto& tool : t.action.tools) {
        if (tool.kind == ToolCommand::Kind::kClose) {
          ++closes;
          EXPECT_EQ(tool.object, c.object);
          EXPECT_EQ(t.action.frame.kind, FrameSpec::Kind::kObject);
          EXPECT_EQ(t.action.frame.from, c.object);
        } else {
          ++opens;
          EXPECT_EQ(t.action.frame.from, c.bin);
        }
      }
      if (t.action.frame.kind == FrameSpec::Kind::kTransfer) {
        EXPECT_GT(t.action.frame.from_hull_m, 0.0);
        EXPECT_GT(t.action.frame.to_hull_m, 0.0);
        EXPECT_NE(Find(t, t.action.frame.from), nullptr);
        EXPECT_NE(Find(t, t.action.frame.to), nullptr);
      }
    }
    EXPECT_EQ(closes, 1u);
    EXPECT_EQ(opens, 1u);
    // The first action is in the frame of the arm (the start TCP pose); the last, the detach
    // motion, in the frame of the bin.
    EXPECT_EQ(b.transitions().front().action.frame.kind, FrameSpec::Kind::kObject);
    EXPECT_EQ(b.transitions().front().action.frame.from, "arm");
    EXPECT_EQ(b.transitions().back().action.frame.from, c.bin);
    // Continuity: last sample of each action = first of the next, in world (demo scene).
    const FramePoses poses =
        MatchScene(b, LoadScene(testing::DemoDir(c.task) + "/scene.yaml")).poses;
    for (std::size_t k = 0; k + 1 < b.transitions().size(); ++k) {
      const Action& a0 = b.transitions()[k].action;
      const Action& a1 = b.transitions()[k + 1].action;
      const Pose end = BuildFrame(a0.frame, poses).ToWorld(a0.segment.samples.back().pose);
      const Pose begin = BuildFrame(a1.frame, poses).ToWorld(a1.segment.samples.front().pose);
      EXPECT_LT((end.position - begin.position).norm(), 1e-12);
    }
  }
}

TEST(LearningBehavior, SavedBehaviorLoadsUnchanged) {
  const Behavior b = LearnTask(testing::DemoDir("pick_blue"), "pick_blue");
  const std::string text = SaveBehavior(b);
  const Behavior again = ParseBehavior(text, "pick_blue.yaml");
  EXPECT_EQ(SaveBehavior(again), text);
  ASSERT_EQ(again.transitions().size(), b.transitions().size());
  for (std::size_t k = 0; k < b.transitions().size(); ++k) {
    const auto& x = b.transitions()[k];
    const auto& y = again.transitions()[k];
    EXPECT_EQ(y.conditions.size(), x.conditions.size());
    for (std::size_t i = 0; i < x.conditions.size(); ++i) {
      EXPECT_EQ(y.conditions[i].ref, x.conditions[i].ref);
      EXPECT_EQ(y.conditions[i].features, x.conditions[i].features);
      EXPECT_EQ(y.conditions[i].applied, x.conditions[i].applied);
    }
    EXPECT_EQ(y.action.frame.from_hull_m, x.action.frame.from_hull_m);
    ASSERT_EQ(y.action.segment.size(), x.action.segment.size());
    for (std::size_t j = 0; j < x.action.segment.size(); ++j) {
      EXPECT_EQ(y.action.segment.samples[j].t_s, x.action.segment.samples[j].t_s);
      EXPECT_EQ(y.action.segment.samples[j].pose.position,
                x.action.segment.samples[j].pose.position);
      EXPECT_LT((y.action.segment.samples[j].pose.orientation.coeffs() -
                 x.action.segment.samples[j].pose.orientation.coeffs())
                    .norm(),
                1e-15);
    }
  }
}

TEST(LearningBehavior, OptionsAndDescription) {
  const Trajectory demo = testing::DemoTrajectory("pick_red");
  const Scene scene = testing::DemoScene("pick_red");
  LearnOptions opt;
  opt.name = "late_binding";
  opt.bind_all_objects_at_start = false;
  const LearnedDemonstration l = Learn(demo, scene, opt);
  EXPECT_EQ(l.behavior.StartConditions().size(), 2u);  // arm and gripper only
  EXPECT_EQ(l.grasped, std::vector<std::string>{"cube_red"});
  const std::string text = DescribeSegments(l, demo);
  EXPECT_NE(text.find("transfer frame f0 -> f1 (cube_red -> bin_red)"), std::string::npos) << text;
  const TemporalDistance temporal(0.05);
  opt.distance = &temporal;
  const LearnedDemonstration lt = Learn(demo, scene, opt);
  // Frames get the time of closest approach; the segmentation still alternates frames.
  EXPECT_GE(lt.segmentation.segments.size(), 3u);
  EXPECT_NE(lt.frames.back().time_s, 0.0);
  opt.name = "";
  EXPECT_THROW(Learn(demo, scene, opt), std::invalid_argument);
}

}  // namespace
}  // namespace robosched::learning
