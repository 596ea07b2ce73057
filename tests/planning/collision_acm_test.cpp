#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "planning_fixture.hpp"
#include "robosched/planning/allowed_collision_matrix.hpp"

namespace robosched::planning {
namespace {

using testing::AboveTable;
using testing::At;
using testing::DefaultRobot;
using testing::TableScene;

using Pairs = std::vector<std::pair<std::string, std::string>>;

TEST(AllowedCollisionMatrixTest, IndicesAreStableAndNamesAreReported) {
  AllowedCollisionMatrix acm;
  EXPECT_EQ(acm.Add("b"), 0);
  EXPECT_EQ(acm.Add("a"), 1);
  EXPECT_EQ(acm.Add("b"), 0);
  EXPECT_EQ(acm.Find("a"), 1);
  EXPECT_EQ(acm.Find("c"), -1);
  EXPECT_EQ(acm.name(1), "a");
  EXPECT_THROW((void)acm.name(2), std::out_of_range);
  EXPECT_THROW(acm.Add(""), std::invalid_argument);
  acm.Allow(0, 1);
  acm.Allow("c", "b");  // Adds "c" (index 2); the earlier pair survives the growth.
  EXPECT_EQ(acm.size(), 3);
  EXPECT_TRUE(acm.IsAllowed(1, 0));
  EXPECT_TRUE(acm.IsAllowed("b", "c"));
  EXPECT_FALSE(acm.IsAllowed("a", "c"));
  EXPECT_FALSE(acm.IsAllowed("a", "nope"));
  EXPECT_FALSE(acm.IsAllowed(0, 0));
  EXPECT_EQ(acm.ExplicitPairs(), (Pairs{{"a", "b"}, {"b", "c"}}));
  EXPECT_THROW(acm.Allow("a", "a"), std::invalid_argument);
  EXPECT_THROW(acm.Allow(0, 7), std::out_of_range);
}

TEST(AllowedCollisionMatrixTest, DisallowRemovesOnlyExplicitPairs) {
  AllowedCollisionMatrix acm;
  const int a = acm.Add("a"), b = acm.Add("b"), c = acm.Add("c");
  acm.SetDefault(a, b, true);
  acm.Allow(a, b);
  acm.Allow(b, c);
  acm.Disallow("a", "b");
  EXPECT_TRUE(acm.IsAllowed(a, b));  // Still a default pair.
  EXPECT_FALSE(acm.IsExplicitlyAllowed(a, b));
  acm.Disallow(b, c);
  EXPECT_FALSE(acm.IsAllowed(b, c));
  acm.Disallow("x", "y");  // Unknown names: nothing to remove.
  EXPECT_EQ(acm.size(), 3);
  acm.Allow(a, c);
  acm.SetDefault(c, b, true);
  EXPECT_EQ(acm.AllowedPairs(), (Pairs{{"a", "b"}, {"a", "c"}, {"b", "c"}}));
  acm.ClearDefaults(b);
  EXPECT_EQ(acm.AllowedPairs(), (Pairs{{"a", "c"}}));
}

TEST(AllowedCollisionMatrixTest, SceneDefaultsFollowTheRobotAndTheHeldObject) {
  CollisionScene scene = TableScene();
  const AllowedCollisionMatrix& acm = scene.allowed_collisions();
  // Adjacent links, the tool with its link, static links on the table.
  EXPECT_TRUE(acm.IsAllowed("lwr_link_1", "lwr_link_2"));
  EXPECT_FALSE(acm.IsAllowed("lwr_link_1", "lwr_link_3"));
  EXPECT_TRUE(acm.IsAllowed("tool", "lwr_link_7"));
  EXPECT_TRUE(acm.IsAllowed("lwr_link_0", "table"));
  EXPECT_FALSE(acm.IsAllowed("lwr_link_3", "table"));
  EXPECT_TRUE(acm.ExplicitPairs().empty());
  // The held object may touch the tool and the bodies named on attach, only while held.
  scene.AddObstacle("bin", BoxShape(Eigen::Vector3d(0.2, 0.2, 0.1), At(0.5, -0.4, 0.05)));
  const std::string gripper = "tool_link";  // Fixed to the TCP link: the gripper's shapes.
  scene.AttachObject("cube", BoxShape(Eigen::Vector3d(0.04, 0.04, 0.04)), {"bin"});
  EXPECT_TRUE(scene.IsCollisionAllowed("cube", gripper));
  EXPECT_TRUE(scene.IsCollisionAllowed("cube", "bin"));
  EXPECT_FALSE(scene.IsCollisionAllowed("cube", "table"));
  EXPECT_FALSE(scene.IsCollisionAllowed("cube", "lwr_link_3"));
  scene.PlaceHeldObject(AboveTable(0.0));  // Now an obstacle: checked against the robot.
  EXPECT_FALSE(scene.IsCollisionAllowed("cube", gripper));
  EXPECT_FALSE(acm.IsAllowed("cube", "bin"));
  // Removing the table removes its pairs with the static links.
  scene.RemoveObstacle("table");
  EXPECT_FALSE(acm.IsAllowed("lwr_link_0", "table"));
}

TEST(AllowedCollisionMatrixTest, PairsByNameApplyToBodiesAddedLater) {
  // As a robot description read before the workcell: "ghost" does not exist yet.
  const Geometry box = BoxShape(Eigen::Vector3d(0.3, 0.3, 0.4), At(0.0, 0.0, 0.7));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  const auto bodies = [&zero](const CollisionScene& s) {
    std::vector<std::string> names;
    for (const CollisionReport& c : s.AllContacts(zero)) names.push_back(c.body_a);
    return names;
  };
  CollisionScene plain = TableScene();
  plain.AddObstacle("ghost", box);
  std::vector<std::string> expected = bodies(plain);  // The stretched arm's links in the box.
  ASSERT_GE(expected.size(), 2u);
  ASSERT_EQ(std::count(expected.begin(), expected.end(), "lwr_link_3"), 1);
  expected.erase(std::find(expected.begin(), expected.end(), "lwr_link_3"));
  AllowedCollisionMatrix description;
  description.Allow("ghost", "lwr_link_3");
  description.Allow("lwr_link_7", "lwr_link_4");
  CollisionScene scene = TableScene();
  scene.AllowCollisions(description);
  EXPECT_TRUE(scene.IsCollisionAllowed("ghost", "lwr_link_3"));
  scene.AddObstacle("ghost", box);
  EXPECT_EQ(bodies(scene), expected);
  EXPECT_EQ(scene.allowed_collisions().ExplicitPairs(),
            (Pairs{{"ghost", "lwr_link_3"}, {"lwr_link_4", "lwr_link_7"}}));
  scene.DisallowCollision("lwr_link_3", "ghost");
  bool link3 = false;
  for (const CollisionReport& c : scene.AllContacts(zero)) link3 |= c.body_a == "lwr_link_3";
  EXPECT_TRUE(link3);
  EXPECT_THROW(scene.AllowCollision("a", "a"), CollisionSceneError);
}

}  // namespace
}  // namespace robosched::planning
