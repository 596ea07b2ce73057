// Robot descriptions within bounds: XML nesting depth and size checked before any parser sees
// the text (depth bombs are refused, not crashed on), the kinematic graph checked to be a tree,
// long attribute values quoted short, and mesh size, line and triangle limits.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "robosched/planning/mesh_io.hpp"
#include "robosched/planning/robot_model.hpp"
#include "robosched/planning/xml_limits.hpp"

namespace robosched::planning {
namespace {

namespace fs = std::filesystem;

template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const RobotModelError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string UrdfError(const std::string& xml) {
  return ErrorOf([&] { RobotModel::ParseUrdf(xml, "test.urdf", "."); });
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// A valid robot whose first link holds `depth` nested unknown elements.
std::string NestedUrdf(int depth) {
  std::string xml = "<robot name=\"r\">\n<link name=\"base\">\n";
  xml.reserve(xml.size() + static_cast<std::size_t>(depth) * 8 + 64);
  for (int i = 0; i < depth; ++i) xml += "<x>";
  for (int i = 0; i < depth; ++i) xml += "</x>";
  xml += "\n</link>\n</robot>\n";
  return xml;
}

std::string Link(const std::string& name) { return "<link name=\"" + name + "\"/>\n"; }
std::string Joint(const std::string& name, const std::string& parent, const std::string& child) {
  return "<joint name=\"" + name + "\" type=\"fixed\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/></joint>\n";
}

class TempFile {
 public:
  TempFile(const std::string& name, const std::string& text)
      : path_(fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + name)) {
    std::ofstream(path_, std::ios::binary) << text;
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

// ---------------------------------------------------------------- XML bounds

TEST(UrdfLimits, HundredThousandDeepRefusedWithoutCrashing) {
  const std::string e = UrdfError(NestedUrdf(100'000));
  EXPECT_TRUE(Contains(e, "test.urdf:3: element <x> is nested 65 deep")) << e;
  EXPECT_TRUE(Contains(e, "limit of 64 levels")) << e;
}

TEST(UrdfLimits, TwentyThousandDeepRefused) {
  const std::string e = UrdfError(NestedUrdf(20'000));
  EXPECT_TRUE(Contains(e, "limit of 64 levels")) << e;
}

TEST(UrdfLimits, NestingWithinTheLimitAccepted) {
  // <robot> and <link> are two levels: 62 more reach the limit exactly.
  const RobotModel r = RobotModel::ParseUrdf(NestedUrdf(62), "ok.urdf", ".");
  EXPECT_EQ(r.links().size(), 1u);
  EXPECT_TRUE(Contains(UrdfError(NestedUrdf(63)), "nested 65 deep"));
}

TEST(UrdfLimits, CommentsCdataAndQuotedBracketsDoNotCount) {
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ELEMENT robot ANY>]>\n"
      "<robot name=\"r\"><!-- <a><b><c> -->\n<link name=\"base\"><![CDATA[<x><x><x>]]>"
      "<visual name=\"a>b\"/></link>\n</robot>\n";
  XmlLimits tight;
  tight.max_depth = 2;
  EXPECT_NO_THROW(CheckXmlLimits(xml, "t.urdf", tight));
  tight.max_depth = 1;
  EXPECT_TRUE(Contains(ErrorOf([&] { CheckXmlLimits(xml, "t.urdf", tight); }),
                       "t.urdf:4: element <link> is nested 2 deep"));
}

TEST(UrdfLimits, OversizedFileRefusedBeforeReading) {
  TempFile f("big.urdf", "<robot name=\"r\"><link name=\"a\"/></robot>\n");
  fs::resize_file(f.path(), 5 * 1024 * 1024);
  const std::string e = ErrorOf([&] { RobotModel::LoadUrdf(f.path()); });
  EXPECT_TRUE(Contains(e, "larger than the URDF file limit of 4194304 bytes")) << e;
}

TEST(UrdfLimits, CommandLineRefusesTheDepthBombWithExitTwo) {
  TempFile f("bomb.urdf", NestedUrdf(100'000));
  TempFile err("bomb.err", "");
  const int status = std::system(
      (std::string(ROBOSCHED_CLI) + " robot " + f.path() + " 2> " + err.path()).c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal";
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

// ---------------------------------------------------------------- the kinematic tree

TEST(UrdfTree, LinkWithTwoParentsRefused) {
  const std::string e = UrdfError("<robot name=\"r\">\n" + Link("a") + Link("b") + Link("c") +
                                  Joint("j1", "a", "c") + Joint("j2", "b", "c") + "</robot>\n");
  EXPECT_TRUE(Contains(e, "link 'c' is the child of two joints, 'j1' (line 5) and 'j2' (line 6)"))
      << e;
}

TEST(UrdfTree, CycleRefusedWithItsJoints) {
  const std::string e = UrdfError("<robot name=\"r\">\n" + Link("root") + Link("a") + Link("b") +
                                  Link("c") + Joint("j0", "root", "a") + Joint("j1", "b", "c") +
                                  Joint("j2", "c", "b") + "</robot>\n");
  EXPECT_TRUE(Contains(e, "form a cycle")) << e;
  EXPECT_TRUE(Contains(e, "'j1' (line 7)")) << e;
  EXPECT_TRUE(Contains(e, "'j2' (line 8)")) << e;
  EXPECT_FALSE(Contains(e, "'j0'")) << e;
}

TEST(UrdfTree, CycleWithoutRootRefused) {
  const std::string e = UrdfError("<robot name=\"r\">\n" + Link("a") + Link("b") +
                                  Joint("ja", "a", "b") + Joint("jb", "b", "a") + "</robot>\n");
  EXPECT_TRUE(Contains(e, "form a cycle")) << e;
}

TEST(UrdfTree, SelfLoopRefused) {
  const std::string e =
      UrdfError("<robot name=\"r\">\n" + Link("a") + Joint("j", "a", "a") + "</robot>\n");
  EXPECT_TRUE(Contains(e, "joint 'j' (line 3) connects link 'a' to itself")) << e;
}

TEST(UrdfTree, MissingParentLinkNamed) {
  const std::string e = UrdfError("<robot name=\"r\">\n" + Link("a") + Link("b") +
                                  Joint("j", "ghost", "b") + "</robot>\n");
  EXPECT_TRUE(Contains(e, "joint 'j' (line 4): parent link 'ghost' does not exist")) << e;
}

TEST(UrdfTree, TwoRootsRefused) {
  const std::string e = UrdfError("<robot name=\"r\">\n" + Link("a") + Link("b") + "</robot>\n");
  EXPECT_TRUE(Contains(e, "2 root links")) << e;
  EXPECT_TRUE(Contains(e, "'a' (line 2), 'b' (line 3)")) << e;
}

TEST(UrdfTree, DuplicateLinkRefused) {
  const std::string e = UrdfError("<robot name=\"r\">\n" + Link("a") + Link("a") + "</robot>\n");
  EXPECT_TRUE(Contains(e, "line 3: link 'a' is defined twice (first at line 2)")) << e;
}

// ---------------------------------------------------------------- long values

TEST(UrdfLimits, LongAttributeValuesQuotedShort) {
  const std::string name(100'000, 'n');
  const std::string bad_type =
      UrdfError("<robot name=\"r\">\n" + Link("a") + Link("b") + "<joint name=\"" + name +
                "\" type=\"spiral\"><parent link=\"a\"/>"
                "<child link=\"b\"/></joint>\n</robot>\n");
  EXPECT_LT(bad_type.size(), 300u) << bad_type.substr(0, 400);
  EXPECT_TRUE(Contains(bad_type, "(100000 bytes)")) << bad_type.substr(0, 400);
  // urdfdom's own message quotes the value it cannot parse: cut too.
  const std::string bad_number =
      UrdfError("<robot name=\"r\">\n" + Link("a") + Link("b") +
                "<joint name=\"j\" type=\"fixed\"><origin xyz=\"0 0 " + std::string(200'000, '9') +
                "x\"/><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>\n");
  EXPECT_TRUE(Contains(bad_number, "not a valid URDF robot")) << bad_number.substr(0, 900);
  EXPECT_LT(bad_number.size(), 800u) << bad_number.substr(0, 900);
}

// ---------------------------------------------------------------- meshes

TEST(MeshLimits, LongObjLineRefused) {
  const std::string e = ErrorOf(
      [] { ParseObj("v 0 0 0\nv 1 0 0\nv 0 1 " + std::string(100'000, '1') + "\n", "m.obj"); });
  EXPECT_TRUE(Contains(e, "m.obj:3")) << e.substr(0, 400);
  EXPECT_LT(e.size(), 300u);
}

TEST(MeshLimits, BadObjValueQuotedShort) {
  const std::string e =
      ErrorOf([] { ParseObj("v 0 0 0\nv 1 0 " + std::string(20'000, 'q') + "\n", "m.obj"); });
  EXPECT_TRUE(Contains(e, "OBJ line 2")) << e.substr(0, 400);
  EXPECT_LT(e.size(), 250u) << e.substr(0, 400);
}

TEST(MeshLimits, TriangleCountCapped) {
  std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::string face = "f 1 2 3\n";
  obj.reserve(obj.size() + face.size() * (kMaxMeshTriangles + 1));
  for (std::uint64_t i = 0; i <= kMaxMeshTriangles; ++i) obj += face;
  const std::string e = ErrorOf([&] { ParseObj(obj, "many.obj"); });
  EXPECT_TRUE(Contains(e, "more than 2000000 triangles")) << e;
}

TEST(MeshLimits, OversizedMeshFileRefused) {
  TempFile f("big.stl", "solid x\nendsolid x\n");
  fs::resize_file(f.path(), kMaxMeshFileBytes + 1);
  const std::string e = ErrorOf([&] { LoadMesh(f.path()); });
  EXPECT_TRUE(Contains(e, "larger than the mesh file limit")) << e;
}

}  // namespace
}  // namespace robosched::planning
