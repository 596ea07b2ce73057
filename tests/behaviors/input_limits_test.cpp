// Input limits of the lowest layer: quoting values in messages, bounded text files, duplicate
// YAML keys, and the times, lengths and speeds of behavior, scene and demonstration files.
#include "robosched/behaviors/input_limits.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "robosched/behaviors/behavior_io.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/behaviors/object_io.hpp"
#include "robosched/behaviors/yaml_fields.hpp"
#include "support/input_error.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::ExpectInputError;
using testing::TempDir;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// ---------------------------------------------------------------- quoting

TEST(InputQuote, ShortValuesAsWritten) {
  EXPECT_EQ(input::Quote("sjf"), "'sjf'");
  EXPECT_EQ(input::Quote(""), "''");
  EXPECT_EQ(input::Quote(std::string(80, 'a')), "'" + std::string(80, 'a') + "'");
}

TEST(InputQuote, LongValuesCutWithTheirSize) {
  const std::string q = input::Quote(std::string(50'000'000, 'x'));
  EXPECT_LE(q.size(), input::kMaxQuotedChars + 30) << q.size();
  EXPECT_EQ(q.substr(0, 81), "'" + std::string(80, 'x'));
  EXPECT_TRUE(Contains(q, "...' (50000000 bytes)")) << q;
}

TEST(InputQuote, ControlCharactersEscaped) {
  EXPECT_EQ(input::Quote("a\nb\tc\x01"), "'a\\nb\\tc\\x01'");
}

TEST(InputQuote, CutsAtCharacterBoundary) {
  // 79 ASCII bytes then a two-byte character straddling the cut: it is left out whole.
  const std::string v = std::string(79, 'a') + "\xc3\xa9" + std::string(10, 'b');
  const std::string c = input::Clip(v);
  EXPECT_EQ(c.substr(0, 79), std::string(79, 'a'));
  EXPECT_EQ(c.substr(79, 3), "...") << c;
}

TEST(InputQuote, InputErrorCutsLongFieldPaths) {
  const InputError e("f.yaml", 3, "objects[0]." + std::string(100'000, 'k'), "unknown field");
  EXPECT_LT(std::string(e.what()).size(), 300u);
  EXPECT_TRUE(Contains(e.what(), "f.yaml:3")) << e.what();
}

// ---------------------------------------------------------------- files and lines

TEST(InputFiles, FiftyMegabyteLineRefusedFromTheFileSize) {
  TempDir dir;
  const std::string path =
      dir.Write("long.yaml", "name: x\njobs:\n  - {id: A, burst_s: 1}\nscheduler: " +
                                 std::string(50 * 1024 * 1024, 'z') + "\n");
  const auto e = ExpectInputError([&] { yaml::LoadFile(path); });
  EXPECT_LT(std::string(e.what()).size(), 300u) << std::string(e.what()).substr(0, 400);
  EXPECT_TRUE(Contains(e.what(), "larger than the YAML file limit of 16777216 bytes")) << e.what();
}

TEST(InputFiles, LongLineInAFileRefusedWithItsLine) {
  TempDir dir;
  const std::string path =
      dir.Write("long.yaml", "name: x\njobs:\n  - {id: A, burst_s: 1}\nscheduler: " +
                                 std::string(10 * 1024 * 1024, 'z') + "\n");
  const auto e = ExpectInputError([&] { yaml::LoadFile(path); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_LT(std::string(e.what()).size(), 300u) << std::string(e.what()).substr(0, 400);
  EXPECT_TRUE(Contains(e.what(), "65536 bytes per line")) << e.what();
}

TEST(InputFiles, LongLineInTextRefused) {
  const std::string text = "a: 1\nb: " + std::string(70'000, 'q') + "\n";
  const auto e = ExpectInputError([&] { yaml::LoadText(text, "mem.yaml"); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), "(line)");
}

TEST(InputFiles, OversizedFileRefusedFromItsSize) {
  TempDir dir;
  const auto path = dir.path() / "huge.yaml";
  { std::ofstream(path) << "a: 1\n"; }
  std::filesystem::resize_file(path, 17 * input::kMiB);  // Sparse: nothing is written.
  const auto e = ExpectInputError([&] { yaml::LoadFile(path.string()); });
  EXPECT_TRUE(Contains(e.what(), "larger than the YAML file limit of 16777216 bytes")) << e.what();
}

TEST(InputFiles, DirectoryRefused) {
  TempDir dir;
  const auto e = ExpectInputError([&] { yaml::LoadFile(dir.path().string()); });
  EXPECT_TRUE(Contains(e.what(), "is a directory")) << e.what();
}

TEST(InputFiles, TrajectoryCsvLineCap) {
  TempDir dir;
  const std::string path =
      dir.Write("demo.csv", "t,x,y,z,qw,qx,qy,qz,gripper\n0,0,0,0,1,0,0,0,0\n1," +
                                std::string(50 * 1024 * 1024, '7') + ",0,0,1,0,0,0,0\n");
  const auto e = ExpectInputError([&] { learning::LoadTrajectoryCsv(path); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_LT(std::string(e.what()).size(), 300u);
}

// ---------------------------------------------------------------- duplicate keys

TEST(InputDuplicateKeys, TopLevelKeyNamesBothLines) {
  const auto e =
      ExpectInputError([] { yaml::LoadText("quantum_s: 2\nname: x\nquantum_s: 3\n", "s.yaml"); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "quantum_s");
  EXPECT_TRUE(Contains(e.what(), "lines 1 and 3")) << e.what();
}

TEST(InputDuplicateKeys, NestedAndInListsWithTheirPath) {
  const auto a =
      ExpectInputError([] { yaml::LoadText("robot:\n  grasp_s: 1\n  grasp_s: 2\n", "s.yaml"); });
  EXPECT_EQ(a.field(), "robot.grasp_s");
  const auto b = ExpectInputError([] {
    yaml::LoadText("jobs:\n  - {id: A, burst_s: 1}\n  - {id: B, burst_s: 1, id: C}\n", "s.yaml");
  });
  EXPECT_EQ(b.field(), "jobs[1].id");
  EXPECT_EQ(b.line(), 3);
}

TEST(InputFiles, DeepNestingRefusedWithItsLine) {
  std::string text = "jobs:\n";
  for (int i = 0; i < 5000; ++i) text += "[\n";
  const auto e = ExpectInputError([&] { yaml::LoadText(text, "deep.yaml"); });
  EXPECT_EQ(e.field(), "(syntax)");
  EXPECT_TRUE(Contains(e.what(), "levels deep")) << e.what();
}

TEST(InputDuplicateKeys, AliasesAreNotDuplicates) {
  const YAML::Node n = yaml::LoadText("a: &p {k: 1, l: 2}\nb: *p\nc: [*p, *p]\n", "s.yaml");
  EXPECT_EQ(n["c"][1]["l"].as<int>(), 2);
}

TEST(InputDuplicateKeys, BehaviorFile) {
  const std::string text =
      "behavior: b\nstates: [s, t]\ninitial: s\nfinal: t\ntransitions:\n"
      "  - from: s\n    to: t\n    conditions: [{ref: arm, type: arm}]\n"
      "    action: {duration_s: 1, duration_s: 2}\n";
  const auto e = ExpectInputError([&] { ParseBehavior(text, "b.yaml"); });
  EXPECT_EQ(e.field(), "transitions[0].action.duration_s");
  EXPECT_EQ(e.line(), 9);
}

TEST(InputDuplicateKeys, SceneAndObjectFiles) {
  const auto e = ExpectInputError([] {
    learning::ParseScene(
        "tcp_start: {position: [0, 0, 0.4]}\nobjects:\n"
        "  - {id: c, type: cube, pose: {position: [0, 0, 0]}, features: {color: red, color: "
        "blue}}\n",
        "scene.yaml");
  });
  EXPECT_EQ(e.field(), "objects[0].features.color");
  const auto o = ExpectInputError([] {
    ParseObjects(yaml::LoadText("- {id: c, type: cube, type: ball, pose: {position: [0, 0, 0]}}\n",
                                "objects.yaml"),
                 "objects.yaml", "objects");
  });
  EXPECT_EQ(o.field(), "[0].type");
}

// ---------------------------------------------------------------- times and lengths

std::string Behavior(const std::string& action) {
  return "behavior: b\nstates: [s, t]\ninitial: s\nfinal: t\ntransitions:\n"
         "  - from: s\n    to: t\n    conditions: [{ref: arm, type: arm}]\n    action: " +
         action + "\n";
}

TEST(InputTimes, BehaviorDurationBeyondTheClockRefused) {
  for (const char* v : {"1e308", "1e10", "3.2e9"}) {
    const auto e = ExpectInputError(
        [&] { ParseBehavior(Behavior(std::string("{duration_s: ") + v + "}"), "b.yaml"); });
    EXPECT_EQ(e.field(), "transitions[0].action.duration_s") << v;
    EXPECT_TRUE(Contains(e.what(), "100 years")) << e.what();
  }
  // 100 years exactly is accepted.
  EXPECT_NO_THROW(ParseBehavior(Behavior("{duration_s: 3155760000}"), "b.yaml"));
}

TEST(InputTimes, BehaviorActionsSummedBeyondTheLimitRefused) {
  const std::string text =
      "behavior: b\nstates: [s, t, u]\ninitial: s\nfinal: u\ntransitions:\n"
      "  - {from: s, to: t, conditions: [{type: arm}], action: {duration_s: 3e9}}\n"
      "  - {from: t, to: u, conditions: [{type: arm}], action: {duration_s: 3e9}}\n";
  const auto e = ExpectInputError([&] { ParseBehavior(text, "b.yaml"); });
  EXPECT_EQ(e.field(), "transitions[1].action");
  EXPECT_EQ(e.line(), 7);
}

TEST(InputTimes, BehaviorSampleTimeAndPositionRefused) {
  const std::string frame = "{frame: {kind: world}, samples: [[0, 0, 0, 0, 1, 0, 0, 0, 0], ";
  const auto t = ExpectInputError(
      [&] { ParseBehavior(Behavior(frame + "[1e308, 0, 0, 0, 1, 0, 0, 0, 0]]}"), "b.yaml"); });
  EXPECT_EQ(t.field(), "transitions[0].action.samples[1][0] (t)");
  const auto x = ExpectInputError(
      [&] { ParseBehavior(Behavior(frame + "[1, 0, 1e308, 0, 1, 0, 0, 0, 0]]}"), "b.yaml"); });
  EXPECT_EQ(x.field(), "transitions[0].action.samples[1][2] (y)");
  EXPECT_TRUE(Contains(x.what(), "[-1000, 1000] m")) << x.what();
  const auto h = ExpectInputError([&] {
    ParseBehavior(Behavior("{frame: {kind: transfer, from: arm, to: arm, from_hull_m: 1e300}, "
                           "samples: [[0, 0, 0, 0, 1, 0, 0, 0, 0]]}"),
                  "b.yaml");
  });
  EXPECT_EQ(h.field(), "transitions[0].action.frame.from_hull_m");
}

TEST(InputTimes, DemonstrationTimesAndPositionsRefused) {
  const std::string head = "t,x,y,z,qw,qx,qy,qz,gripper\n0,0.4,0,0.4,0,1,0,0,0\n";
  const auto t = ExpectInputError(
      [&] { learning::ParseTrajectoryCsv(head + "1e308,0.4,0,0.4,0,1,0,0,0\n", "d.csv"); });
  EXPECT_EQ(t.field(), "t");
  EXPECT_EQ(t.line(), 3);
  const auto x = ExpectInputError(
      [&] { learning::ParseTrajectoryCsv(head + "1,1e308,0,0.4,0,1,0,0,0\n", "d.csv"); });
  EXPECT_EQ(x.field(), "x");
  const auto z = ExpectInputError(
      [&] { learning::ParseTrajectoryCsv(head + "1,0.4,0,-2000,0,1,0,0,0\n", "d.csv"); });
  EXPECT_EQ(z.field(), "z");
}

TEST(InputTimes, DemonstrationLongCellQuotedShort) {
  const std::string text = "t,x,y,z,qw,qx,qy,qz,gripper\n0,0.4,0,0.4,0,1,0,0,0\n1," +
                           std::string(3000, 'n') + ",0,0.4,0,1,0,0,0\n";
  const auto e = ExpectInputError([&] { learning::ParseTrajectoryCsv(text, "d.csv"); });
  EXPECT_EQ(e.field(), "x");
  EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
  EXPECT_TRUE(Contains(e.what(), "(3000 bytes)")) << e.what();
}

TEST(InputTimes, ScenePositionsAndSizesRefused) {
  const auto p = ExpectInputError([] {
    learning::ParseScene(
        "tcp_start: {position: [1e308, 0, 0.4]}\nobjects:\n"
        "  - {id: c, type: cube, pose: {position: [0, 0, 0]}}\n",
        "scene.yaml");
  });
  EXPECT_EQ(p.field(), "tcp_start.position[0]");
  const auto s = ExpectInputError([] {
    learning::ParseScene(
        "tcp_start: {position: [0, 0, 0.4]}\nobjects:\n"
        "  - {id: c, type: cube, size: [0.1, 5e3, 0.1], pose: {position: [0, 0, "
        "0]}}\n",
        "scene.yaml");
  });
  EXPECT_EQ(s.field(), "objects[0].size[1]");
}

TEST(InputTimes, LongStringValueQuotedShort) {
  const auto e = ExpectInputError([] {
    ParseBehavior(Behavior("{frame: {kind: " + std::string(20'000, 'w') +
                           "}, samples: [[0, 0, 0, 0, 1, 0, 0, 0, 0]]}"),
                  "b.yaml");
  });
  EXPECT_LT(std::string(e.what()).size(), 250u) << e.what();
  EXPECT_TRUE(Contains(e.what(), "(20000 bytes)")) << e.what();
}

TEST(InputTimes, SecondsToNanosecondsAtTheClocksEdges) {
  EXPECT_EQ(input::SecondsToNanoseconds(1.5), 1'500'000'000);
  EXPECT_EQ(input::SecondsToNanoseconds(-2.0), -2'000'000'000);
  EXPECT_EQ(input::SecondsToNanoseconds(2.5e-9), 3);  // Ties away from zero.
  EXPECT_TRUE(input::SecondsToNanoseconds(9.2e9).has_value());
  EXPECT_FALSE(input::SecondsToNanoseconds(9.3e9).has_value());
  EXPECT_FALSE(input::SecondsToNanoseconds(-9.3e9).has_value());
  EXPECT_FALSE(input::SecondsToNanoseconds(1e308).has_value());
  EXPECT_FALSE(input::SecondsToNanoseconds(std::nan("")).has_value());
}

}  // namespace
}  // namespace robosched
