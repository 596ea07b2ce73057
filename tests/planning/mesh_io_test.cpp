// STL (binary, ASCII) and OBJ readers: well-formed, scaled, truncated and malformed input.
#include "robosched/planning/mesh_io.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace robosched::planning {
namespace {

std::string ErrorOf(auto&& fn) {
  try {
    fn();
  } catch (const RobotModelError& e) {
    return e.what();
  }
  return "(no error)";
}

void PutU32(std::string* s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void PutF32(std::string* s, float f) {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, 4);
  PutU32(s, u);
}

/// A binary STL of two triangles sharing an edge (a unit square in z = 0).
std::string BinarySquare() {
  std::string s(80, ' ');
  s.replace(0, 5, "solid");  // Binary files may start with "solid" too.
  PutU32(&s, 2);
  const float tris[2][9] = {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) PutF32(&s, k == 2 ? 1.0f : 0.0f);  // Normal.
    for (float v : t) PutF32(&s, v);
    s.append(2, '\0');
  }
  return s;
}

TEST(Stl, BinaryMergesSharedVerticesAndScales) {
  const TriangleMesh m = ParseStl(BinarySquare(), "square.stl", Eigen::Vector3d(2, 3, 1));
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.source, "square.stl");
  EXPECT_EQ(m.vertices[m.triangles[0][2]], Eigen::Vector3d(2, 3, 0));
  EXPECT_EQ(m.triangles[1][0], m.triangles[0][0]);
}

TEST(Stl, TruncatedBinaryIsAnError) {
  std::string s = BinarySquare();
  s.resize(s.size() - 10);
  const std::string e = ErrorOf([&] { ParseStl(s, "cut.stl"); });
  EXPECT_NE(e.find("cut.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("2 triangles"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([] { ParseStl("abc", "tiny.stl"); }).find("too short"), std::string::npos);
}

constexpr const char* kAsciiStl = R"(solid tri
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 0 0
      vertex 0 1.5e0 0
    endloop
  endfacet
  facet normal 0 0 1
    outer loop
      vertex 1 0 0
      vertex 1 1 0
      vertex 0 1.5 0
    endloop
  endfacet
endsolid tri
)";

TEST(Stl, Ascii) {
  const TriangleMesh m = ParseStl(kAsciiStl, "a.stl");
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.vertices[m.triangles[0][2]], Eigen::Vector3d(0, 1.5, 0));
}

TEST(Stl, TruncatedOrMalformedAsciiIsAnError) {
  std::string cut = kAsciiStl;
  cut.resize(cut.find("endloop"));
  EXPECT_NE(ErrorOf([&] { ParseStl(cut, "cut.stl"); }).find("truncated"), std::string::npos);
  std::string bad = kAsciiStl;
  bad.replace(bad.find("1.5e0"), 5, "1.5x0");
  const std::string e = ErrorOf([&] { ParseStl(bad, "bad.stl"); });
  EXPECT_NE(e.find("bad.stl: ASCII STL line 6"), std::string::npos) << e;
  std::string four = kAsciiStl;
  four.insert(four.find("    endloop"), "      vertex 0 0 1\n");
  EXPECT_NE(ErrorOf([&] { ParseStl(four, "q.stl"); }).find("exactly 3 vertices"),
            std::string::npos);
}

TEST(Obj, PolygonsNegativeIndicesAndSlashForms) {
  const std::string obj =
      "# a unit square and a triangle\nmtllib x.mtl\no sq\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vn 0 0 1\nvt 0 0\ns off\nf 1/1/1 2/1/1 3/1/1 4/1/1\nv 0 0 1 1.0\nf -1//1 1//1 2//1\n"
      "f 5/1 1/1 4/1\n";
  const TriangleMesh m = ParseObj(obj, "s.obj", Eigen::Vector3d(1, 1, 0.5));
  ASSERT_EQ(m.vertices.size(), 5u);
  ASSERT_EQ(m.triangles.size(), 4u);  // The quad fans into two.
  EXPECT_EQ(m.triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<int, 3>{4, 0, 1}));
  EXPECT_EQ(m.vertices[4], Eigen::Vector3d(0, 0, 0.5));
}

TEST(Obj, TruncatedOrMalformedIsAnError) {
  const std::string cut = "v 0 0 0\nv 1 0 0\nv 0 1";
  const std::string e = ErrorOf([&] { ParseObj(cut, "cut.obj"); });
  EXPECT_NE(e.find("cut.obj: OBJ line 3"), std::string::npos) << e;
  const std::string range = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  EXPECT_NE(ErrorOf([&] { ParseObj(range, "r.obj"); }).find("out of range"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseObj("v 0 0 0\n", "e.obj"); }).find("no faces"), std::string::npos);
  EXPECT_NE(
      ErrorOf([] { ParseObj("v 0 0 0\nv 1 0 0\nf 1 2\n", "f.obj"); }).find("at least 3 vertices"),
      std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseObj("v 0 0 0\nv 1 0 0\nv 1 1 1\nf 1 x 2\n", "g.obj");
            }).find("bad vertex reference 'x'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseObj("v 0 nan 0\n", "n.obj"); }).find("line 1"), std::string::npos);
}

TEST(LoadMesh, ByExtensionAndRealFiles) {
  if (!std::filesystem::exists(std::string(ROBOSCHED_SHARED_DIR) + "/robots"))
    GTEST_SKIP() << "third-party robots not found (configure with -DROBOSCHED_SHARED_DIR=...)";

  const std::string kuka = std::string(ROBOSCHED_SHARED_DIR) +
                           "/robots/kuka_lwr4_bullet3/meshes_arm/convex/arm_base_convex.stl";
  const TriangleMesh stl = LoadMesh(kuka);
  std::ifstream in(kuka, std::ios::binary);
  char header[84];
  in.read(header, 84);
  std::uint32_t n = 0;
  std::memcpy(&n, header + 80, 4);
  EXPECT_EQ(stl.triangles.size(), n);
  EXPECT_GT(stl.vertices.size(), 3u);
  EXPECT_LT(stl.vertices.size(), 3 * n);
  const TriangleMesh obj = LoadMesh(std::string(ROBOSCHED_SHARED_DIR) +
                                    "/robots/franka_panda_pybullet/meshes/collision/link0.obj");
  EXPECT_EQ(obj.vertices.size(), 102u);
  EXPECT_EQ(obj.triangles.size(), 200u);
  EXPECT_NE(ErrorOf([] { LoadMesh("/nonexistent_dir/m.stl"); }).find("cannot open"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { LoadMesh("robot.dae"); }).find("unsupported mesh format"),
            std::string::npos);
}

}  // namespace
}  // namespace robosched::planning
