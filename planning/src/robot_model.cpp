#include "robosched/planning/robot_model.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/planning/mesh_io.hpp"
#include "robosched/planning/xml_limits.hpp"

namespace robosched::planning {

namespace fk {
/// One joint as forward kinematics needs it, flattened.
struct Step {
  int parent = 0, child = 0, dof = -1;
  JointType type = JointType::kFixed;
  int unit_axis = -1;  ///< 0, 1, 2 when the axis is +-x, +-y, +-z; -1 otherwise.
  double axis_sign = 1.0;
  bool origin_rotation_identity = true;
  Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};
}  // namespace fk

/// The loaded model plus what forward kinematics needs, laid out for a fast loop.
struct RobotModel::Data {
  std::string name;
  std::string source;
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::vector<int> movable;
  std::map<std::string, int, std::less<>> link_index;
  int tool_link = -1;
  Tool tool;
  std::vector<std::string> warnings;
  std::vector<std::vector<int>> chain;  ///< Per link: joint indices from the root to the link.
  std::vector<fk::Step> steps;          ///< One per joint (same index).
  Eigen::VectorXd lower, upper, velocity;
};

namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  throw RobotModelError(fmt::format("{}: {}", source, what));
}

using input::Quote;

/// urdfdom's own messages quote attribute values whole ("Unable to parse component [VALUE] to
/// a double"): every word is cut like a quoted value, and the whole text to a readable length.
std::string ClipUrdfdomLog(std::string_view log) {
  constexpr std::size_t kMaxChars = 600;
  std::string out;
  std::size_t i = 0;
  while (i < log.size() && out.size() < kMaxChars) {
    const std::size_t space = log.find(' ', i);
    const std::size_t end = space == std::string_view::npos ? log.size() : space;
    out += input::Clip(log.substr(i, end - i));
    if (end < log.size()) out += ' ';
    i = end + 1;
  }
  if (i < log.size()) out += "...";
  return out;
}

/// Collects urdfdom's console_bridge messages while it parses (console_bridge is global, so
/// parses are serialised).
class CaptureConsole : public console_bridge::OutputHandler {
 public:
  CaptureConsole() { console_bridge::useOutputHandler(this); }
  ~CaptureConsole() override { console_bridge::restorePreviousOutputHandler(); }
  CaptureConsole(const CaptureConsole&) = delete;
  CaptureConsole& operator=(const CaptureConsole&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

std::mutex& ParseMutex() {
  static std::mutex m;
  return m;
}

/// What urdfdom does not tell us: document order, and clear messages for the common mistakes.
struct XmlFacts {
  std::map<std::string, int> joint_order;  ///< Joint name -> position in the document.
  std::vector<std::string> link_names;     ///< Document order.
};

/// The kinematic graph of the document must be a tree: every joint names a parent and a child
/// link that exist, no link is the child of two joints, exactly one link (the root) is no
/// joint's child, and every link is reached from the root (else the rest form a cycle).
void CheckTree(const TiXmlElement* robot, const std::string& source) {
  struct LinkInfo {
    int line = 0;
    int parent_joint = -1;  ///< Index into `joints`.
    std::vector<int> child_joints;
  };
  struct JointInfo {
    std::string name, parent, child;
    int line = 0;
  };
  std::map<std::string, LinkInfo, std::less<>> links;
  std::vector<std::string> link_order;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l;
       l = l->NextSiblingElement("link")) {
    const std::string name = l->Attribute("name");
    const auto [it, inserted] = links.emplace(name, LinkInfo{l->Row(), -1, {}});
    if (!inserted) {
      Fail(source, fmt::format("line {}: link {} is defined twice (first at line {})", l->Row(),
                               Quote(name), it->second.line));
    }
    link_order.push_back(name);
  }
  std::vector<JointInfo> joints;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    JointInfo info;
    info.name = j->Attribute("name");
    info.line = j->Row();
    for (const char* end : {"parent", "child"}) {
      const TiXmlElement* e = j->FirstChildElement(end);
      const char* link = e != nullptr ? e->Attribute("link") : nullptr;
      if (link == nullptr) {
        Fail(source, fmt::format("joint {} (line {}) has no <{} link=\"...\"/>", Quote(info.name),
                                 info.line, end));
      }
      if (links.find(link) == links.end()) {
        Fail(source, fmt::format("joint {} (line {}): {} link {} does not exist", Quote(info.name),
                                 info.line, end, Quote(link)));
      }
      (std::string_view(end) == "parent" ? info.parent : info.child) = link;
    }
    if (info.parent == info.child) {
      Fail(source, fmt::format("joint {} (line {}) connects link {} to itself (a cycle)",
                               Quote(info.name), info.line, Quote(info.child)));
    }
    const int index = static_cast<int>(joints.size());
    LinkInfo& child = links.find(info.child)->second;
    if (child.parent_joint >= 0) {
      const JointInfo& first = joints[static_cast<std::size_t>(child.parent_joint)];
      Fail(source, fmt::format("link {} is the child of two joints, {} (line {}) and {} (line {}): "
                               "a URDF is a tree, every link but the root has one parent joint",
                               Quote(info.child), Quote(first.name), first.line, Quote(info.name),
                               info.line));
    }
    child.parent_joint = index;
    links.find(info.parent)->second.child_joints.push_back(index);
    joints.push_back(std::move(info));
  }
  if (links.empty()) return;  // urdfdom reports a robot without links.
  std::vector<std::string> roots;
  for (const auto& name : link_order) {
    if (links.find(name)->second.parent_joint < 0) roots.push_back(name);
  }
  if (roots.size() > 1) {
    std::vector<std::string> shown;
    for (std::size_t i = 0; i < roots.size() && i < 4; ++i) {
      shown.push_back(
          fmt::format("{} (line {})", Quote(roots[i]), links.find(roots[i])->second.line));
    }
    Fail(source,
         fmt::format("{} root links (no joint's child): {}{}; a URDF has exactly one root "
                     "(connect the others with joints)",
                     roots.size(), fmt::join(shown, ", "), roots.size() > 4 ? ", ..." : ""));
  }
  // Walk down from the root; a link not reached lies on a cycle of parent joints.
  std::set<std::string, std::less<>> reached;
  std::vector<std::string> todo = roots;
  while (!todo.empty()) {
    const std::string name = std::move(todo.back());
    todo.pop_back();
    if (!reached.insert(name).second) continue;
    for (int j : links.find(name)->second.child_joints)
      todo.push_back(joints[static_cast<std::size_t>(j)].child);
  }
  for (const auto& name : link_order) {
    if (reached.count(name) > 0) continue;
    // Follow parent joints from `name` until a link repeats: that loop is the cycle.
    std::vector<int> path;
    std::set<std::string, std::less<>> on_path;
    std::string at = name;
    while (on_path.insert(at).second) {
      const int pj = links.find(at)->second.parent_joint;
      path.push_back(pj);
      at = joints[static_cast<std::size_t>(pj)].parent;
    }
    // `path` runs up from `name`; the cycle is its part from the joint whose child is `at`.
    std::size_t first = 0;
    while (joints[static_cast<std::size_t>(path[first])].child != at) ++first;
    std::vector<std::string> cycle;
    for (std::size_t k = first; k < path.size() && cycle.size() < 6; ++k) {
      const JointInfo& j = joints[static_cast<std::size_t>(path[k])];
      cycle.push_back(fmt::format("{} (line {})", Quote(j.name), j.line));
    }
    Fail(source, fmt::format("joints {}{} form a cycle through link {}: a URDF is a tree",
                             fmt::join(cycle, ", "), cycle.size() >= 6 ? ", ..." : "", Quote(at)));
  }
}

XmlFacts CheckXml(const std::string& xml, const std::string& source) {
  CheckXmlLimits(xml, source);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    Fail(source, fmt::format("malformed XML at line {}, column {}: {}", doc.ErrorRow(),
                             doc.ErrorCol(), doc.ErrorDesc()));
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    Fail(source, "expected a <robot> root element (URDF)");
  }
  XmlFacts facts;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l;
       l = l->NextSiblingElement("link")) {
    const char* name = l->Attribute("name");
    if (name == nullptr) Fail(source, fmt::format("line {}: <link> without a name", l->Row()));
    facts.link_names.emplace_back(name);
  }
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    if (j->Attribute("name") == nullptr)
      Fail(source, fmt::format("line {}: <joint> without a name", j->Row()));
  }
  CheckTree(robot, source);
  int order = 0;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    const char* name_c = j->Attribute("name");
    if (name_c == nullptr) Fail(source, fmt::format("line {}: <joint> without a name", j->Row()));
    const std::string name = name_c;
    const char* type_c = j->Attribute("type");
    const std::string type = type_c ? type_c : "";
    if (type == "floating" || type == "planar") {
      Fail(source, fmt::format("joint {} (line {}) has type '{}': robosched supports revolute, "
                               "continuous, prismatic and fixed joints",
                               Quote(name), j->Row(), type));
    }
    if (type != "revolute" && type != "continuous" && type != "prismatic" && type != "fixed") {
      Fail(source, fmt::format("joint {} (line {}) has unknown type {}: expected revolute, "
                               "continuous, prismatic or fixed",
                               Quote(name), j->Row(), Quote(type)));
    }
    const TiXmlElement* limit = j->FirstChildElement("limit");
    if ((type == "revolute" || type == "prismatic") && limit == nullptr) {
      Fail(source, fmt::format("joint {} (line {}) is {} but has no <limit lower upper effort "
                               "velocity> element",
                               Quote(name), j->Row(), type));
    }
    if (limit != nullptr) {
      for (const char* attr : {"effort", "velocity"}) {
        if (limit->Attribute(attr) == nullptr) {
          Fail(source, fmt::format("joint {} (line {}): <limit> needs a '{}' attribute",
                                   Quote(name), limit->Row(), attr));
        }
      }
    }
    if (!facts.joint_order.emplace(name, order++).second) {
      Fail(source, fmt::format("joint name {} is used twice (line {})", Quote(name), j->Row()));
    }
  }
  return facts;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  t.linear() = q.normalized().toRotationMatrix();
  return t;
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

/// Resolves a URDF mesh filename (see docs/robot-model.md); returns the candidates tried in
/// `tried` and an empty string when none exists.
std::string ResolveMesh(const std::string& filename, const std::string& base_dir,
                        std::vector<std::string>* tried) {
  const fs::path base = base_dir.empty() ? fs::path(".") : fs::path(base_dir);
  std::vector<fs::path> candidates;
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  if (filename.starts_with(kPackage)) {
    const std::string rest_all = filename.substr(kPackage.size());
    const auto slash = rest_all.find('/');
    const std::string package = slash == std::string::npos ? rest_all : rest_all.substr(0, slash);
    const std::string rest = slash == std::string::npos ? "" : rest_all.substr(slash + 1);
    fs::path dir = base;
    for (int level = 0; level < 4; ++level) {
      candidates.push_back(dir / rest);
      candidates.push_back(dir / package / rest);
      if (!dir.has_parent_path() || dir.parent_path() == dir) break;
      dir = dir.parent_path();
    }
  } else if (filename.starts_with(kFile)) {
    candidates.emplace_back(filename.substr(kFile.size()));
  } else {
    const fs::path p(filename);
    candidates.push_back(p.is_absolute() ? p : base / p);
  }
  for (const auto& c : candidates) {
    const std::string s = c.lexically_normal().string();
    if (std::find(tried->begin(), tried->end(), s) == tried->end()) tried->push_back(s);
    if (IsFile(c)) return s;
  }
  return {};
}

std::string JoinTried(const std::vector<std::string>& tried) {
  std::string out;
  for (const auto& t : tried) out += (out.empty() ? "" : ", ") + t;
  return out;
}

Geometry ConvertGeometry(const urdf::Geometry& g, const urdf::Pose& origin,
                         const std::string& base_dir, const std::string& link,
                         const std::string& source,
                         std::map<std::string, std::shared_ptr<const TriangleMesh>>* cache) {
  Geometry out;
  out.origin = ToIsometry(origin);
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      out.kind = Geometry::Kind::kBox;
      out.box_size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      if ((out.box_size.array() <= 0.0).any()) {
        Fail(source, fmt::format("link {}: box size must be positive", Quote(link)));
      }
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      out.kind = Geometry::Kind::kCylinder;
      out.radius = c.radius;
      out.length = c.length;
      if (c.radius <= 0.0 || c.length <= 0.0) {
        Fail(source,
             fmt::format("link {}: cylinder radius and length must be positive", Quote(link)));
      }
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(g);
      out.kind = Geometry::Kind::kSphere;
      out.radius = s.radius;
      if (s.radius <= 0.0)
        Fail(source, fmt::format("link {}: sphere radius must be positive", Quote(link)));
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      out.kind = Geometry::Kind::kMesh;
      std::vector<std::string> tried;
      const std::string path = ResolveMesh(m.filename, base_dir, &tried);
      if (path.empty()) {
        Fail(source, fmt::format("link {}: collision mesh {} not found (tried {})", Quote(link),
                                 Quote(m.filename), JoinTried(tried)));
      }
      const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
      const std::string key = fmt::format("{}|{}|{}|{}", path, scale.x(), scale.y(), scale.z());
      auto it = cache->find(key);
      if (it == cache->end()) {
        try {
          it = cache->emplace(key, std::make_shared<const TriangleMesh>(LoadMesh(path, scale)))
                   .first;
        } catch (const RobotModelError& e) {
          Fail(source, fmt::format("link {}: collision mesh: {}", Quote(link), e.what()));
        }
      }
      out.mesh = it->second;
      break;
    }
  }
  return out;
}

/// Rotation by angle q about the unit axis a (Rodrigues), written out to stay allocation-free.
inline Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& a, double q) {
  const double c = std::cos(q), s = std::sin(q), v = 1.0 - c;
  Eigen::Matrix3d r;
  r << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return r;
}

using fk::Step;

Step MakeStep(const Joint& j) {
  Step st;
  st.parent = j.parent_link;
  st.child = j.child_link;
  st.dof = j.dof_index;
  st.type = j.type;
  st.r0 = j.origin.linear();
  st.t0 = j.origin.translation();
  st.origin_rotation_identity = st.r0.isIdentity(1e-15);
  st.axis = j.axis;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(std::abs(j.axis[k]) - 1.0) < 1e-15) {
      st.unit_axis = k;
      st.axis_sign = j.axis[k] > 0 ? 1.0 : -1.0;
    }
  }
  return st;
}

/// parent * origin * motion(q), into `child` (which must not alias `parent`).
inline void ComposeStep(const Step& st, const double* q, const Eigen::Isometry3d& parent,
                        Eigen::Isometry3d* child) {
  Eigen::Matrix3d r;
  if (st.origin_rotation_identity) {
    r = parent.linear();
  } else {
    r.noalias() = parent.linear() * st.r0;
  }
  child->translation() = parent.translation() + parent.linear() * st.t0;
  auto out = child->linear();
  switch (st.type) {
    case JointType::kRevolute:
    case JointType::kContinuous: {
      if (st.unit_axis < 0) {
        out.noalias() = r * AxisRotation(st.axis, q[st.dof]);
        break;
      }
      const double angle = st.axis_sign * q[st.dof];
      const double c = std::cos(angle), s = std::sin(angle);
      // r * R_axis(angle), touching only the two columns the rotation mixes.
      const int a = (st.unit_axis + 1) % 3, b = (st.unit_axis + 2) % 3;
      out.col(st.unit_axis) = r.col(st.unit_axis);
      out.col(a) = c * r.col(a) + s * r.col(b);
      out.col(b) = c * r.col(b) - s * r.col(a);
      break;
    }
    case JointType::kPrismatic:
      out = r;
      child->translation() += r * (st.axis * q[st.dof]);
      break;
    case JointType::kFixed:
      out = r;
      break;
  }
}

}  // namespace

RobotModel RobotModel::LoadUrdf(const std::string& path, Tool tool) {
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw RobotModelError(fmt::format("{}: cannot open URDF file", path));
  }
  const std::string xml = ReadXmlFile(path);
  const fs::path p(path);
  return ParseUrdf(xml, path, p.has_parent_path() ? p.parent_path().string() : ".",
                   std::move(tool));
}

RobotModel RobotModel::ParseUrdf(const std::string& xml, const std::string& source,
                                 const std::string& base_dir, Tool tool) {
  const XmlFacts facts = CheckXml(xml, source);
  urdf::ModelInterfaceSharedPtr model;
  std::string urdf_log;
  {
    std::lock_guard<std::mutex> lock(ParseMutex());
    CaptureConsole capture;
    model = urdf::parseURDF(xml);
    urdf_log = capture.text();
  }
  if (!model) {
    Fail(source, fmt::format("not a valid URDF robot: {}",
                             urdf_log.empty() ? "urdfdom rejected it" : ClipUrdfdomLog(urdf_log)));
  }
  auto data = std::make_shared<Data>();
  data->name = model->getName();
  data->source = source;
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) Fail(source, "no root link");

  std::map<std::string, std::shared_ptr<const TriangleMesh>> mesh_cache;
  // Depth-first from the root, children in the document order of their joints.
  struct Item {
    urdf::LinkConstSharedPtr link;
    int parent_joint;
  };
  std::vector<Item> stack{{root, -1}};
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const urdf::Link& ul = *item.link;
    const int link_index = static_cast<int>(data->links.size());
    Link link;
    link.name = ul.name;
    link.parent_joint = item.parent_joint;
    for (const auto& c : ul.collision_array) {
      if (!c || !c->geometry) continue;
      link.collision.push_back(
          ConvertGeometry(*c->geometry, c->origin, base_dir, ul.name, source, &mesh_cache));
    }
    for (const auto& v : ul.visual_array) {
      if (!v || !v->geometry || v->geometry->type != urdf::Geometry::MESH) continue;
      const auto& m = static_cast<const urdf::Mesh&>(*v->geometry);
      std::vector<std::string> tried;
      if (ResolveMesh(m.filename, base_dir, &tried).empty()) {
        data->warnings.push_back(fmt::format(
            "{}: link {}: visual mesh {} not found, ignored (visual geometry is not used)", source,
            Quote(ul.name), Quote(m.filename)));
      }
    }
    data->link_index.emplace(link.name, link_index);
    data->links.push_back(std::move(link));
    if (item.parent_joint >= 0) {
      data->joints[static_cast<std::size_t>(item.parent_joint)].child_link = link_index;
    }

    std::vector<urdf::JointSharedPtr> children = ul.child_joints;
    std::sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return facts.joint_order.at(a->name) < facts.joint_order.at(b->name);
    });
    // Push in reverse so the first child in the document is visited first.
    std::vector<Item> pushed;
    for (const auto& uj : children) {
      Joint j;
      j.name = uj->name;
      j.parent_link = link_index;
      j.origin = ToIsometry(uj->parent_to_joint_origin_transform);
      switch (uj->type) {
        case urdf::Joint::REVOLUTE:
          j.type = JointType::kRevolute;
          break;
        case urdf::Joint::CONTINUOUS:
          j.type = JointType::kContinuous;
          break;
        case urdf::Joint::PRISMATIC:
          j.type = JointType::kPrismatic;
          break;
        case urdf::Joint::FIXED:
          j.type = JointType::kFixed;
          break;
        default:
          Fail(source, fmt::format("joint {}: unsupported joint type", Quote(uj->name)));
      }
      if (j.type != JointType::kFixed) {
        const Eigen::Vector3d axis(uj->axis.x, uj->axis.y, uj->axis.z);
        if (axis.norm() < 1e-9) Fail(source, fmt::format("joint {}: zero <axis>", Quote(j.name)));
        j.axis = axis.normalized();
        if (uj->limits) j.velocity = uj->limits->velocity;
        if (j.type == JointType::kContinuous) {
          const bool given = uj->limits && uj->limits->lower < uj->limits->upper;
          j.lower = given ? uj->limits->lower : -std::numbers::pi;
          j.upper = given ? uj->limits->upper : std::numbers::pi;
        } else {
          j.lower = uj->limits->lower;
          j.upper = uj->limits->upper;
          if (!(j.lower <= j.upper)) {
            Fail(source, fmt::format("joint {}: lower limit {} is above upper limit {}",
                                     Quote(j.name), j.lower, j.upper));
          }
        }
        if (j.velocity < 0.0) {
          Fail(source,
               fmt::format("joint {}: negative velocity limit {}", Quote(j.name), j.velocity));
        }
      }
      const auto child = model->getLink(uj->child_link_name);
      if (!child) {
        Fail(source, fmt::format("joint {}: child link {} does not exist", Quote(j.name),
                                 Quote(uj->child_link_name)));
      }
      data->joints.push_back(std::move(j));
      pushed.push_back({child, static_cast<int>(data->joints.size()) - 1});
    }
    for (auto it = pushed.rbegin(); it != pushed.rend(); ++it) stack.push_back(*it);
  }
  // The DFS appends joints when their parent is visited, so reorder joints by the DFS order of
  // their child links to keep "parents before children" and q order depth-first.
  {
    std::vector<int> order(data->joints.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return data->joints[static_cast<std::size_t>(a)].child_link <
             data->joints[static_cast<std::size_t>(b)].child_link;
    });
    std::vector<int> new_index(order.size());
    std::vector<Joint> sorted;
    sorted.reserve(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      new_index[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
      sorted.push_back(data->joints[static_cast<std::size_t>(order[k])]);
    }
    data->joints = std::move(sorted);
    for (auto& l : data->links) {
      if (l.parent_joint >= 0) l.parent_joint = new_index[static_cast<std::size_t>(l.parent_joint)];
    }
  }
  for (std::size_t i = 0; i < data->joints.size(); ++i) {
    Joint& j = data->joints[i];
    if (j.type != JointType::kFixed) {
      j.dof_index = static_cast<int>(data->movable.size());
      data->movable.push_back(static_cast<int>(i));
    }
  }
  for (const Joint& j : data->joints) data->steps.push_back(MakeStep(j));
  const int n = static_cast<int>(data->movable.size());
  data->lower.resize(n);
  data->upper.resize(n);
  data->velocity.resize(n);
  for (int k = 0; k < n; ++k) {
    const Joint& j =
        data->joints[static_cast<std::size_t>(data->movable[static_cast<std::size_t>(k)])];
    data->lower[k] = j.lower;
    data->upper[k] = j.upper;
    data->velocity[k] = j.velocity;
  }
  data->chain.resize(data->links.size());
  for (std::size_t l = 1; l < data->links.size(); ++l) {
    const int pj = data->links[l].parent_joint;
    const auto& parent_chain = data->chain[static_cast<std::size_t>(
        data->joints[static_cast<std::size_t>(pj)].parent_link)];
    data->chain[l] = parent_chain;
    data->chain[l].push_back(pj);
  }

  // The tool.
  if (!tool.attach_link.empty()) {
    const auto it = data->link_index.find(tool.attach_link);
    if (it == data->link_index.end()) {
      Fail(source, fmt::format("tool attach link {} does not exist in robot {}",
                               Quote(tool.attach_link), Quote(data->name)));
    }
    data->tool_link = it->second;
  } else {
    // The child link of the longest chain of revolute/continuous joints (all movable joints if
    // there is none), then on through fixed joints while the fixed child is unique.
    auto count = [&](std::size_t l, bool rotary_only) {
      int c = 0;
      for (int j : data->chain[l]) {
        const JointType t = data->joints[static_cast<std::size_t>(j)].type;
        if (t == JointType::kFixed) continue;
        if (rotary_only && t == JointType::kPrismatic) continue;
        ++c;
      }
      return c;
    };
    int best_rotary = 0;
    for (std::size_t l = 0; l < data->links.size(); ++l)
      best_rotary = std::max(best_rotary, count(l, true));
    const bool rotary = best_rotary > 0;
    int best = -1, best_count = -1;
    for (std::size_t l = 0; l < data->links.size(); ++l) {
      const int c = count(l, rotary);
      const int pj = data->links[l].parent_joint;
      const bool ends_movable =
          pj >= 0 && data->joints[static_cast<std::size_t>(pj)].type != JointType::kFixed;
      if ((ends_movable || l == 0) && c > best_count) {
        best = static_cast<int>(l);
        best_count = c;
      }
    }
    for (;;) {
      int fixed_child = -1, fixed_children = 0;
      for (const auto& j : data->joints) {
        if (j.parent_link == best && j.type == JointType::kFixed) {
          fixed_child = j.child_link;
          ++fixed_children;
        }
      }
      if (fixed_children != 1) break;
      best = fixed_child;
    }
    data->tool_link = best;
    tool.attach_link = data->links[static_cast<std::size_t>(best)].name;
  }
  data->tool = std::move(tool);
  RobotModel robot;
  robot.data_ = std::move(data);
  return robot;
}

const std::string& RobotModel::name() const { return data_->name; }
int RobotModel::dof() const { return static_cast<int>(data_->movable.size()); }
const std::vector<Link>& RobotModel::links() const { return data_->links; }
const std::vector<Joint>& RobotModel::joints() const { return data_->joints; }
const std::vector<int>& RobotModel::movable_joints() const { return data_->movable; }
int RobotModel::LinkIndex(const std::string& name) const {
  const auto it = data_->link_index.find(name);
  return it == data_->link_index.end() ? -1 : it->second;
}
int RobotModel::tool_link() const { return data_->tool_link; }
const Tool& RobotModel::tool() const { return data_->tool; }
Eigen::VectorXd RobotModel::lower_limits() const { return data_->lower; }
Eigen::VectorXd RobotModel::upper_limits() const { return data_->upper; }
Eigen::VectorXd RobotModel::velocity_limits() const { return data_->velocity; }
std::vector<std::string> RobotModel::warnings() const { return data_->warnings; }
const std::string& RobotModel::source() const { return data_->source; }

void RobotModel::CheckSize(const Eigen::VectorXd& q) const {
  if (q.size() != dof()) {
    throw std::invalid_argument(
        fmt::format("robot '{}': expected {} joint values, got {}", data_->name, dof(), q.size()));
  }
}

void RobotModel::ForwardKinematics(const Eigen::VectorXd& q,
                                   std::vector<Eigen::Isometry3d>* link_poses) const {
  ForwardKinematicsFrom(q, Eigen::Isometry3d::Identity(), link_poses);
}

void RobotModel::ForwardKinematics(const Eigen::VectorXd& q, const Eigen::Isometry3d& root_pose,
                                   KinematicsWorkspace* workspace) const {
  ForwardKinematicsFrom(q, root_pose, &workspace->link_poses);
}

void RobotModel::ForwardKinematicsFrom(const Eigen::VectorXd& q, const Eigen::Isometry3d& root_pose,
                                       std::vector<Eigen::Isometry3d>* link_poses) const {
  CheckSize(q);
  const Data& d = *data_;
  if (link_poses->size() != d.links.size()) link_poses->resize(d.links.size());
  auto& poses = *link_poses;
  poses[0] = root_pose;
  const double* qd = q.data();
  for (const Step& st : d.steps) {
    ComposeStep(st, qd, poses[static_cast<std::size_t>(st.parent)],
                &poses[static_cast<std::size_t>(st.child)]);
  }
}

Eigen::Isometry3d RobotModel::LinkPose(const Eigen::VectorXd& q, int link) const {
  CheckSize(q);
  if (link < 0 || link >= static_cast<int>(data_->links.size())) {
    throw std::out_of_range(
        fmt::format("robot '{}': link index {} out of range", data_->name, link));
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int j : data_->chain[static_cast<std::size_t>(link)]) {
    const Eigen::Isometry3d parent = t;
    ComposeStep(data_->steps[static_cast<std::size_t>(j)], q.data(), parent, &t);
  }
  return t;
}

Eigen::Isometry3d RobotModel::TcpPose(const Eigen::VectorXd& q) const {
  return LinkPose(q, data_->tool_link) * data_->tool.tcp;
}

void RobotModel::TcpJacobian(const Eigen::VectorXd& q, Eigen::Isometry3d* tcp,
                             Eigen::Matrix<double, 6, Eigen::Dynamic>* jacobian) const {
  CheckSize(q);
  auto& jac = *jacobian;
  if (jac.cols() != dof()) jac.resize(6, dof());
  jac.setZero();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // First pass: store each movable joint's world axis (rows 3-5) and origin (rows 0-2).
  for (int ji : data_->chain[static_cast<std::size_t>(data_->tool_link)]) {
    const Joint& j = data_->joints[static_cast<std::size_t>(ji)];
    const Eigen::Isometry3d parent = t;
    ComposeStep(data_->steps[static_cast<std::size_t>(ji)], q.data(), parent, &t);
    if (j.type == JointType::kFixed) continue;
    const Eigen::Vector3d axis = t.linear() * j.axis;
    jac.block<3, 1>(3, j.dof_index) = axis;
    // The joint origin: for prismatic joints the motion does not matter (axis only).
    jac.block<3, 1>(0, j.dof_index) =
        parent.translation() + parent.linear() * j.origin.translation();
    if (j.type == JointType::kPrismatic) jac.block<3, 1>(0, j.dof_index).setZero();
  }
  *tcp = t * data_->tool.tcp;
  const Eigen::Vector3d p = tcp->translation();
  for (int ji : data_->chain[static_cast<std::size_t>(data_->tool_link)]) {
    const Joint& j = data_->joints[static_cast<std::size_t>(ji)];
    if (j.type == JointType::kFixed) continue;
    const Eigen::Vector3d axis = jac.block<3, 1>(3, j.dof_index);
    if (j.type == JointType::kPrismatic) {
      jac.block<3, 1>(0, j.dof_index) = axis;
      jac.block<3, 1>(3, j.dof_index).setZero();
    } else {
      const Eigen::Vector3d origin = jac.block<3, 1>(0, j.dof_index);
      jac.block<3, 1>(0, j.dof_index) = axis.cross(p - origin);
    }
  }
}

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::TcpJacobian(const Eigen::VectorXd& q) const {
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, dof());
  Eigen::Isometry3d tcp;
  TcpJacobian(q, &tcp, &jac);
  return jac;
}

bool RobotModel::WithinLimits(const Eigen::VectorXd& q, double tolerance) const {
  CheckSize(q);
  for (int k = 0; k < dof(); ++k) {
    const Joint& j =
        data_->joints[static_cast<std::size_t>(data_->movable[static_cast<std::size_t>(k)])];
    if (j.type == JointType::kContinuous) continue;
    if (!(q[k] >= j.lower - tolerance && q[k] <= j.upper + tolerance)) return false;
  }
  return true;
}

std::vector<std::pair<int, int>> RobotModel::AdjacentLinkPairs() const {
  // Rigid groups: links joined by fixed joints.
  const std::size_t n = data_->links.size();
  std::vector<int> group(n);
  for (std::size_t l = 0; l < n; ++l) {
    const int pj = data_->links[l].parent_joint;
    group[l] = (pj >= 0 && data_->joints[static_cast<std::size_t>(pj)].type == JointType::kFixed)
                   ? group[static_cast<std::size_t>(
                         data_->joints[static_cast<std::size_t>(pj)].parent_link)]
                   : static_cast<int>(l);
  }
  std::set<std::pair<int, int>> groups_joined;
  for (const Joint& j : data_->joints) {
    const int a = group[static_cast<std::size_t>(j.parent_link)];
    const int b = group[static_cast<std::size_t>(j.child_link)];
    if (a != b) groups_joined.emplace(std::min(a, b), std::max(a, b));
  }
  std::vector<std::pair<int, int>> out;
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const int ga = group[a], gb = group[b];
      if (ga == gb || groups_joined.count({std::min(ga, gb), std::max(ga, gb)}) > 0) {
        out.emplace_back(static_cast<int>(a), static_cast<int>(b));
      }
    }
  }
  return out;
}

}  // namespace robosched::planning
