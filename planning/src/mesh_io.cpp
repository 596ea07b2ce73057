#include "robosched/planning/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::planning {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  throw RobotModelError(fmt::format("{}: {}", source, what));
}

using input::Quote;

/// Text meshes (ASCII STL, OBJ): lines within kMaxMeshLineBytes.
void CheckMeshText(std::string_view text, const std::string& source, const char* kind) {
  try {
    input::CheckText(text, source, input::TextLimits{kMaxMeshFileBytes, kMaxMeshLineBytes, kind});
  } catch (const InputError& e) {
    throw RobotModelError(e.what());
  }
}

void CheckTriangles(std::uint64_t n, const std::string& source) {
  if (n > kMaxMeshTriangles) {
    Fail(source, fmt::format("more than {} triangles (the mesh limit; collision meshes are "
                             "usually simplified to a few thousand)",
                             kMaxMeshTriangles));
  }
}

/// Merges bit-identical vertices so the mesh shares them between triangles.
class MeshBuilder {
 public:
  MeshBuilder(std::string source, const Eigen::Vector3d& scale) : scale_(scale) {
    mesh_.source = std::move(source);
  }
  int Vertex(double x, double y, double z) {
    const Key key{x, y, z};
    auto [it, inserted] = index_.try_emplace(key, static_cast<int>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.emplace_back(x * scale_.x(), y * scale_.y(), z * scale_.z());
    return it->second;
  }
  void Triangle(int a, int b, int c) {
    CheckTriangles(mesh_.triangles.size() + 1, mesh_.source);
    mesh_.triangles.push_back({a, b, c});
  }
  TriangleMesh Take() { return std::move(mesh_); }

 private:
  using Key = std::array<double, 3>;
  Eigen::Vector3d scale_;
  TriangleMesh mesh_;
  std::map<Key, int> index_;
};

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

/// Splits on spaces and tabs.
std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t b = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

bool ToDouble(std::string_view s, double* v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*v);
}

bool ToInt(std::string_view s, long* v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

float ReadFloatLe(const char* p) {
  std::uint32_t u = 0;
  for (int i = 3; i >= 0; --i) u = (u << 8) | static_cast<unsigned char>(p[i]);
  return std::bit_cast<float>(u);
}

TriangleMesh ParseBinaryStl(const std::string& bytes, const std::string& source,
                            const Eigen::Vector3d& scale, std::uint32_t n) {
  MeshBuilder b(source, scale);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* p = bytes.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;  // Skip normal.
    std::array<int, 3> idx{};
    for (int k = 0; k < 3; ++k) {
      const double x = ReadFloatLe(p + 12 * k), y = ReadFloatLe(p + 12 * k + 4),
                   z = ReadFloatLe(p + 12 * k + 8);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        Fail(source, fmt::format("binary STL triangle {} has a non-finite vertex", t));
      }
      idx[static_cast<std::size_t>(k)] = b.Vertex(x, y, z);
    }
    b.Triangle(idx[0], idx[1], idx[2]);
  }
  return b.Take();
}

TriangleMesh ParseAsciiStl(const std::string& text, const std::string& source,
                           const Eigen::Vector3d& scale) {
  CheckMeshText(text, source, "ASCII STL file");
  MeshBuilder b(source, scale);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::vector<int> facet;
  bool in_facet = false, saw_end = false;
  while (std::getline(in, line)) {
    ++line_no;
    const auto tok = Tokens(line);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    if (kw == "vertex") {
      double x = 0, y = 0, z = 0;
      if (!in_facet || tok.size() != 4 || !ToDouble(tok[1], &x) || !ToDouble(tok[2], &y) ||
          !ToDouble(tok[3], &z)) {
        Fail(source, fmt::format("ASCII STL line {}: expected 'vertex X Y Z' inside a facet, got "
                                 "{}",
                                 line_no, Quote(Trim(line))));
      }
      facet.push_back(b.Vertex(x, y, z));
    } else if (kw == "facet") {
      if (in_facet) Fail(source, fmt::format("ASCII STL line {}: facet inside a facet", line_no));
      in_facet = true;
      facet.clear();
    } else if (kw == "endfacet") {
      if (!in_facet || facet.size() != 3) {
        Fail(source, fmt::format("ASCII STL line {}: a facet needs exactly 3 vertices, got {}",
                                 line_no, facet.size()));
      }
      b.Triangle(facet[0], facet[1], facet[2]);
      in_facet = false;
    } else if (kw == "endsolid") {
      saw_end = true;
      break;
    } else if (kw != "solid" && kw != "outer" && kw != "endloop") {
      Fail(source, fmt::format("ASCII STL line {}: unexpected {}", line_no, Quote(kw)));
    }
  }
  if (in_facet || !saw_end) {
    Fail(source, "ASCII STL is truncated (no closing 'endfacet'/'endsolid')");
  }
  TriangleMesh m = b.Take();
  if (m.triangles.empty()) Fail(source, "ASCII STL has no facets");
  return m;
}

std::string ReadFile(const std::string& path) {
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw RobotModelError(fmt::format("{}: cannot open mesh file", path));
  }
  try {
    return input::ReadTextFile(path, input::TextLimits{kMaxMeshFileBytes, 0, "mesh file"});
  } catch (const InputError& e) {
    throw RobotModelError(e.what());
  }
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

TriangleMesh ParseStl(const std::string& bytes, const std::string& source,
                      const Eigen::Vector3d& scale) {
  if (bytes.size() > kMaxMeshFileBytes) {
    Fail(source, fmt::format("{} bytes, more than the mesh file limit of {} bytes", bytes.size(),
                             kMaxMeshFileBytes));
  }
  if (bytes.size() >= 84) {
    std::uint32_t n = 0;
    for (int i = 3; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(bytes[80 + i]);
    if (bytes.size() == 84 + 50 * static_cast<std::uint64_t>(n) && n > 0) {
      CheckTriangles(n, source);
      return ParseBinaryStl(bytes, source, scale, n);
    }
    const bool ascii = bytes.compare(0, 5, "solid") == 0 &&
                       std::find(bytes.begin(), bytes.end(), '\0') == bytes.end();
    if (!ascii) {
      Fail(source, fmt::format("binary STL header announces {} triangles ({} bytes) but the file "
                               "has {} bytes (truncated or not an STL file)",
                               n, 84 + 50 * static_cast<std::uint64_t>(n), bytes.size()));
    }
  } else if (bytes.compare(0, 5, "solid") != 0) {
    Fail(source, fmt::format("STL file of {} bytes is too short for a binary STL header (84 "
                             "bytes) and is not ASCII STL",
                             bytes.size()));
  }
  return ParseAsciiStl(bytes, source, scale);
}

TriangleMesh ParseObj(const std::string& text, const std::string& source,
                      const Eigen::Vector3d& scale) {
  CheckMeshText(text, source, "OBJ file");
  TriangleMesh mesh;
  mesh.source = source;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::vector<int> face;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    const auto tok = Tokens(std::string_view(line).substr(0, hash));
    if (tok.empty()) continue;
    if (tok[0] == "v") {
      double c[3];
      if (tok.size() < 4 || tok.size() > 7 || !ToDouble(tok[1], &c[0]) ||
          !ToDouble(tok[2], &c[1]) || !ToDouble(tok[3], &c[2])) {
        Fail(source,
             fmt::format("OBJ line {}: expected 'v X Y Z', got {}", line_no, Quote(Trim(line))));
      }
      mesh.vertices.emplace_back(c[0] * scale.x(), c[1] * scale.y(), c[2] * scale.z());
    } else if (tok[0] == "f") {
      if (tok.size() < 4) {
        Fail(source, fmt::format("OBJ line {}: a face needs at least 3 vertices, got {}", line_no,
                                 Quote(Trim(line))));
      }
      face.clear();
      const long nv = static_cast<long>(mesh.vertices.size());
      for (std::size_t k = 1; k < tok.size(); ++k) {
        const std::string_view ref = tok[k].substr(0, tok[k].find('/'));
        long i = 0;
        if (!ToInt(ref, &i) || i == 0) {
          Fail(source, fmt::format("OBJ line {}: bad vertex reference {}", line_no, Quote(tok[k])));
        }
        const long zero_based = i > 0 ? i - 1 : nv + i;
        if (zero_based < 0 || zero_based >= nv) {
          Fail(source, fmt::format("OBJ line {}: vertex index {} out of range (1..{} defined so "
                                   "far)",
                                   line_no, i, nv));
        }
        face.push_back(static_cast<int>(zero_based));
      }
      CheckTriangles(mesh.triangles.size() + face.size() - 2, source);
      for (std::size_t k = 1; k + 1 < face.size(); ++k) {
        mesh.triangles.push_back({face[0], face[k], face[k + 1]});
      }
    }
  }
  if (mesh.triangles.empty()) {
    Fail(source, fmt::format("OBJ has no faces ({} vertices; empty or truncated file)",
                             mesh.vertices.size()));
  }
  return mesh;
}

TriangleMesh LoadMesh(const std::string& path, const Eigen::Vector3d& scale) {
  const std::string ext = Lower(path.size() >= 4 ? path.substr(path.size() - 4) : path);
  if (ext == ".stl") return ParseStl(ReadFile(path), path, scale);
  if (ext == ".obj") return ParseObj(ReadFile(path), path, scale);
  throw RobotModelError(fmt::format(
      "{}: unsupported mesh format (robosched reads .stl and .obj collision meshes)", path));
}

}  // namespace robosched::planning
