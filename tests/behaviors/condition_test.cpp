// match(c, r) of Sec. 2.1: equality, numeric ranges, sets and applied-behavior counts.

#include "robosched/behaviors/condition.hpp"

#include <gtest/gtest.h>

namespace robosched {
namespace {

Resource Cube(const std::string& color, double mass_kg) {
  Resource r;
  r.id = "cube_" + color;
  r.type = "cube";
  r.features["color"] = color;
  r.features["mass"] = mass_kg;
  return r;
}

FeatureRequirement Equals(const std::string& name, FeatureValue v) {
  FeatureRequirement f;
  f.name = name;
  f.op = FeatureRequirement::Op::kEquals;
  f.value = std::move(v);
  return f;
}

FeatureRequirement Range(const std::string& name, double lo, double hi) {
  FeatureRequirement f;
  f.name = name;
  f.op = FeatureRequirement::Op::kRange;
  f.min = lo;
  f.max = hi;
  return f;
}

FeatureRequirement OneOf(const std::string& name, std::vector<FeatureValue> values) {
  FeatureRequirement f;
  f.name = name;
  f.op = FeatureRequirement::Op::kOneOf;
  f.one_of = std::move(values);
  return f;
}

TEST(Match, TypeMustBeEqual) {
  Condition c;
  c.type = "cube";
  EXPECT_TRUE(Match(c, Cube("red", 0.1)));
  c.type = "box";
  EXPECT_FALSE(Match(c, Cube("red", 0.1)));
}

TEST(Match, EqualityOnStringsAndNumbers) {
  Condition c;
  c.type = "cube";
  c.features = {Equals("color", std::string("red"))};
  EXPECT_TRUE(Match(c, Cube("red", 0.1)));
  EXPECT_FALSE(Match(c, Cube("blue", 0.1)));
  // A number never equals a string, even with the same spelling.
  c.features = {Equals("mass", std::string("0.1"))};
  EXPECT_FALSE(Match(c, Cube("red", 0.1)));
  c.features = {Equals("mass", 0.1)};
  EXPECT_TRUE(Match(c, Cube("red", 0.1)));
  EXPECT_FALSE(Match(c, Cube("red", 0.2)));
}

TEST(Match, MissingFeatureFails) {
  Condition c;
  c.type = "cube";
  c.features = {Equals("material", std::string("wood"))};
  EXPECT_FALSE(Match(c, Cube("red", 0.1)));
  c.features = {Range("height", 0.0, 1.0)};
  EXPECT_FALSE(Match(c, Cube("red", 0.1)));
}

TEST(Match, RangeIsInclusiveAndNumericOnly) {
  Condition c;
  c.type = "cube";
  c.features = {Range("mass", 0.1, 0.3)};
  EXPECT_TRUE(Match(c, Cube("red", 0.1)));  // lower bound
  EXPECT_TRUE(Match(c, Cube("red", 0.2)));
  EXPECT_TRUE(Match(c, Cube("red", 0.3)));  // upper bound
  EXPECT_FALSE(Match(c, Cube("red", 0.09)));
  EXPECT_FALSE(Match(c, Cube("red", 0.31)));
  // A range on a string feature never matches.
  c.features = {Range("color", -1e300, 1e300)};
  EXPECT_FALSE(Match(c, Cube("red", 0.2)));
}

TEST(Match, OneOfSets) {
  Condition c;
  c.type = "cube";
  c.features = {OneOf("color", {std::string("red"), std::string("green")})};
  EXPECT_TRUE(Match(c, Cube("red", 0.1)));
  EXPECT_TRUE(Match(c, Cube("green", 0.1)));
  EXPECT_FALSE(Match(c, Cube("blue", 0.1)));
  c.features = {OneOf("mass", {0.1, 0.5})};
  EXPECT_TRUE(Match(c, Cube("blue", 0.5)));
  EXPECT_FALSE(Match(c, Cube("blue", 0.3)));
}

TEST(Match, AllRequirementsMustHold) {
  Condition c;
  c.type = "cube";
  c.features = {Equals("color", std::string("red")), Range("mass", 0.0, 0.15)};
  EXPECT_TRUE(Match(c, Cube("red", 0.1)));
  EXPECT_FALSE(Match(c, Cube("red", 0.2)));
  EXPECT_FALSE(Match(c, Cube("blue", 0.1)));
}

TEST(Match, AppliedAtLeastAndAtMost) {
  Resource r = Cube("red", 0.1);
  Condition fresh;  // the default start condition of a learned behavior: not yet applied
  fresh.type = "cube";
  fresh.applied = {{"pick", 0, 0}};
  Condition done_once;  // temporal coordination: "pick" must have been applied first
  done_once.type = "cube";
  done_once.applied = {{"pick", 1, std::nullopt}};
  Condition between;
  between.type = "cube";
  between.applied = {{"pick", 1, 2}};

  EXPECT_TRUE(Match(fresh, r));
  EXPECT_FALSE(Match(done_once, r));
  EXPECT_FALSE(Match(between, r));
  r.applied["pick"] = 1;
  EXPECT_FALSE(Match(fresh, r));
  EXPECT_TRUE(Match(done_once, r));
  EXPECT_TRUE(Match(between, r));
  r.applied["pick"] = 3;
  EXPECT_TRUE(Match(done_once, r));
  EXPECT_FALSE(Match(between, r));
  // Counts of other behaviors do not interfere.
  r.applied = {{"place", 5}};
  EXPECT_TRUE(Match(fresh, r));
}

TEST(Condition, SameRequirementsIgnoresRef) {
  Condition a;
  a.ref = "first";
  a.type = "cube";
  a.features = {Equals("color", std::string("red"))};
  Condition b = a;
  b.ref = "second";
  EXPECT_TRUE(a.SameRequirements(b));
  b.features = {Equals("color", std::string("blue"))};
  EXPECT_FALSE(a.SameRequirements(b));
  b = a;
  b.applied = {{"pick", 0, 0}};
  EXPECT_FALSE(a.SameRequirements(b));
  b = a;
  b.type = "box";
  EXPECT_FALSE(a.SameRequirements(b));
}

TEST(Condition, DescribeNamesRefTypeAndRequirements) {
  Condition c;
  c.ref = "part";
  c.type = "cube";
  c.features = {Equals("color", std::string("red"))};
  c.applied = {{"pick_red", 0, 0}};
  const std::string d = Describe(c);
  EXPECT_NE(d.find("part"), std::string::npos) << d;
  EXPECT_NE(d.find("cube"), std::string::npos) << d;
  EXPECT_NE(d.find("color=red"), std::string::npos) << d;
  EXPECT_NE(d.find("applied(pick_red)<=0"), std::string::npos) << d;
}

}  // namespace
}  // namespace robosched
