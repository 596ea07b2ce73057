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
#include "robosched/planning/robot_model.hpp"
#include "robosched/planning/xml_limits.hpp"
#include "robot_model_data.hpp"

namespace robosched::planning {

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
    if (limit != nullptr && (type == "revolute" || type == "prismatic")) {
      // URDF would default both to 0, a joint that cannot move: almost always a forgotten range.
      for (const char* attr : {"lower", "upper"}) {
        if (limit->Attribute(attr) == nullptr) {
          Fail(source, fmt::format("joint {} (line {}) is {}: its <limit> needs lower and upper "
                                   "(the joint's range; missing '{}')",
                                   Quote(name), limit->Row(), type, attr));
        }
      }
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

/// urdfdom's joint type as ours (CheckXml has refused floating and planar joints).
JointType ConvertJointType(int type, const std::string& joint, const std::string& source) {
  if (type == urdf::Joint::REVOLUTE) return JointType::kRevolute;
  if (type == urdf::Joint::CONTINUOUS) return JointType::kContinuous;
  if (type == urdf::Joint::PRISMATIC) return JointType::kPrismatic;
  if (type == urdf::Joint::FIXED) return JointType::kFixed;
  Fail(source, fmt::format("joint {}: unsupported joint type", Quote(joint)));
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
      j.type = ConvertJointType(uj->type, uj->name, source);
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
  for (const Joint& j : data->joints) data->steps.push_back(fk::MakeStep(j));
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
}  // namespace robosched::planning
