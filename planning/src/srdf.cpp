#include "robosched/planning/srdf.hpp"

#include <fmt/format.h>
#include <tinyxml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/planning/xml_limits.hpp"

namespace robosched::planning {
namespace {

using input::Quote;

constexpr XmlLimits kSrdfLimits{XmlLimits{}.max_file_bytes, XmlLimits{}.max_depth, "SRDF file"};

[[noreturn]] void Fail(const std::string& source, int line, const std::string& what) {
  throw RobotModelError(fmt::format("{}:{}: {}", source, line, what));
}

/// A required attribute of `e`, not empty.
std::string Required(const TiXmlElement* e, const char* attr, const std::string& source) {
  const char* v = e->Attribute(attr);
  if (v == nullptr || *v == '\0') {
    Fail(source, e->Row(), fmt::format("<{}> needs a '{}' attribute", e->Value(), attr));
  }
  return v;
}

std::string Optional(const TiXmlElement* e, const char* attr) {
  const char* v = e->Attribute(attr);
  return v == nullptr ? std::string() : std::string(v);
}

double Number(const TiXmlElement* e, const char* attr, const std::string& source) {
  const std::string text = Required(e, attr, source);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    Fail(source, e->Row(),
         fmt::format("<{}> {}={}: expected a finite number (rad, or m for prismatic joints)",
                     e->Value(), attr, Quote(text)));
  }
  return v;
}

SrdfGroup ReadGroup(const TiXmlElement* g, const std::string& source,
                    std::vector<std::string>* passive_joints) {
  SrdfGroup group;
  group.name = Required(g, "name", source);
  group.line = g->Row();
  for (const TiXmlElement* c = g->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const std::string kind = c->Value();
    if (kind == "chain") {
      group.chains.emplace_back(Required(c, "base_link", source), Required(c, "tip_link", source));
    } else if (kind == "joint") {
      group.joints.push_back(Required(c, "name", source));
    } else if (kind == "link") {
      group.links.push_back(Required(c, "name", source));
    } else if (kind == "group") {
      group.subgroups.push_back(Required(c, "name", source));
    } else if (kind == "passive_joint") {
      passive_joints->push_back(Required(c, "name", source));
    } else {
      Fail(
          source, c->Row(),
          fmt::format(
              "<{}> inside group {}: expected <chain>, <joint>, <link>, <group> or <passive_joint>",
              input::Clip(kind), Quote(group.name)));
    }
  }
  return group;
}

SrdfGroupState ReadGroupState(const TiXmlElement* s, const std::string& source) {
  SrdfGroupState state;
  state.name = Required(s, "name", source);
  state.group = Required(s, "group", source);
  state.line = s->Row();
  for (const TiXmlElement* j = s->FirstChildElement(); j; j = j->NextSiblingElement()) {
    if (std::string(j->Value()) != "joint") {
      Fail(source, j->Row(),
           fmt::format("<{}> inside group_state {}: expected <joint name value/>",
                       input::Clip(j->Value()), Quote(state.name)));
    }
    state.joints.emplace_back(Required(j, "name", source), Number(j, "value", source));
  }
  return state;
}

/// Top-level elements MoveIt defines that robosched does not use.
bool IgnoredElement(const std::string& kind) {
  static const std::set<std::string, std::less<>> kIgnored = {
      "virtual_joint", "enable_collisions", "disable_default_collisions",
      "link_sphere_approximation", "joint_property"};
  return kIgnored.count(kind) > 0;
}

}  // namespace

const SrdfGroup* SemanticDescription::FindGroup(const std::string& name) const {
  for (const auto& g : groups) {
    if (g.name == name) return &g;
  }
  return nullptr;
}

const SrdfGroupState* SemanticDescription::FindGroupState(const std::string& name) const {
  for (const auto& s : group_states) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

SemanticDescription ParseSrdf(const std::string& xml, const std::string& source) {
  CheckXmlLimits(xml, source, kSrdfLimits);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw RobotModelError(fmt::format("{}:{}: malformed XML at column {}: {}", source,
                                      doc.ErrorRow(), doc.ErrorCol(), doc.ErrorDesc()));
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    throw RobotModelError(fmt::format("{}: expected a <robot> root element (SRDF)", source));
  }
  SemanticDescription out;
  out.source = source;
  out.robot_name = Optional(robot, "name");
  std::set<std::string, std::less<>> group_names, state_names;
  for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string kind = e->Value();
    if (kind == "group") {
      out.groups.push_back(ReadGroup(e, source, &out.passive_joints));
      if (!group_names.insert(out.groups.back().name).second) {
        Fail(source, e->Row(),
             fmt::format("group {} is defined twice", Quote(out.groups.back().name)));
      }
    } else if (kind == "group_state") {
      out.group_states.push_back(ReadGroupState(e, source));
      const SrdfGroupState& s = out.group_states.back();
      if (!state_names.insert(s.name).second) {
        Fail(source, e->Row(),
             fmt::format("group_state {} is defined twice (robot.home_joints names one state)",
                         Quote(s.name)));
      }
    } else if (kind == "end_effector") {
      out.end_effectors.push_back(SrdfEndEffector{
          Required(e, "name", source), Required(e, "group", source),
          Required(e, "parent_link", source), Optional(e, "parent_group"), e->Row()});
    } else if (kind == "disable_collisions") {
      SrdfDisabledPair p{Required(e, "link1", source), Required(e, "link2", source),
                         Optional(e, "reason"), e->Row()};
      if (p.link1 == p.link2) {
        Fail(source, e->Row(),
             fmt::format("<disable_collisions> names link {} twice: expected two links",
                         Quote(p.link1)));
      }
      out.disabled_collisions.push_back(std::move(p));
    } else if (kind == "passive_joint") {
      out.passive_joints.push_back(Required(e, "name", source));
    } else if (!IgnoredElement(kind)) {
      Fail(source, e->Row(),
           fmt::format("unknown SRDF element <{}>: expected group, group_state, end_effector, "
                       "disable_collisions, passive_joint or virtual_joint",
                       input::Clip(kind)));
    }
  }
  return out;
}

SemanticDescription LoadSrdf(const std::string& path) {
  return ParseSrdf(ReadXmlFile(path, kSrdfLimits), path);
}

void CheckAgainst(const SemanticDescription& srdf, const RobotModel& robot) {
  std::set<std::string, std::less<>> joint_names;
  for (const auto& j : robot.joints()) joint_names.insert(j.name);
  std::vector<std::string> unknown;
  auto link = [&](const std::string& name, int line, const char* what) {
    if (robot.LinkIndex(name) < 0) {
      unknown.push_back(fmt::format("line {}: {} link {}", line, what, Quote(name)));
    }
  };
  auto joint = [&](const std::string& name, int line, const char* what) {
    if (joint_names.count(name) == 0) {
      unknown.push_back(fmt::format("line {}: {} joint {}", line, what, Quote(name)));
    }
  };
  auto group = [&](const std::string& name, int line, const char* what) {
    if (srdf.FindGroup(name) == nullptr) {
      unknown.push_back(fmt::format("line {}: {} group {}", line, what, Quote(name)));
    }
  };
  for (const auto& g : srdf.groups) {
    for (const auto& [base, tip] : g.chains) {
      link(base, g.line, "chain base");
      link(tip, g.line, "chain tip");
    }
    for (const auto& j : g.joints) joint(j, g.line, "group");
    for (const auto& l : g.links) link(l, g.line, "group");
    for (const auto& s : g.subgroups) group(s, g.line, "subgroup");
  }
  for (const auto& s : srdf.group_states) {
    group(s.group, s.line, "group_state's");
    for (const auto& [name, value] : s.joints) joint(name, s.line, "group_state");
  }
  for (const auto& e : srdf.end_effectors) {
    group(e.group, e.line, "end_effector");
    link(e.parent_link, e.line, "end_effector parent");
    if (!e.parent_group.empty()) group(e.parent_group, e.line, "end_effector parent");
  }
  for (const auto& p : srdf.disabled_collisions) {
    link(p.link1, p.line, "disable_collisions");
    link(p.link2, p.line, "disable_collisions");
  }
  if (unknown.empty()) return;
  constexpr std::size_t kShown = 8;
  std::vector<std::string> shown(
      unknown.begin(),
      unknown.begin() + static_cast<std::ptrdiff_t>(std::min(unknown.size(), kShown)));
  throw RobotModelError(fmt::format(
      "{}: {} name(s) not in robot {} ({}): {}{}", srdf.source, unknown.size(), Quote(robot.name()),
      robot.source(), fmt::join(shown, "; "), unknown.size() > kShown ? "; ..." : ""));
}

Eigen::VectorXd GroupStateJoints(const SemanticDescription& srdf, const RobotModel& robot,
                                 const std::string& name, const Eigen::VectorXd& fallback) {
  const SrdfGroupState* state = srdf.FindGroupState(name);
  if (state == nullptr) {
    std::vector<std::string> names;
    for (const auto& s : srdf.group_states) names.push_back(Quote(s.name));
    throw RobotModelError(fmt::format(
        "{}: no group_state {} (robot.home_joints); the file has {}", srdf.source, Quote(name),
        names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
  }
  Eigen::VectorXd q = fallback;
  for (const auto& [joint, value] : state->joints) {
    int dof = -1;
    const Joint* found = nullptr;
    for (const auto& j : robot.joints()) {
      if (j.name == joint) {
        found = &j;
        dof = j.dof_index;
      }
    }
    if (found == nullptr || dof < 0) {
      throw RobotModelError(fmt::format("{}:{}: group_state {}: joint {} is {} in robot {}",
                                        srdf.source, state->line, Quote(name), Quote(joint),
                                        found == nullptr ? "unknown" : "not movable",
                                        Quote(robot.name())));
    }
    if (found->type != JointType::kContinuous &&
        (value < found->lower - 1e-9 || value > found->upper + 1e-9)) {
      throw RobotModelError(fmt::format(
          "{}:{}: group_state {}: joint {} = {} is outside its limits [{}, {}]", srdf.source,
          state->line, Quote(name), Quote(joint), value, found->lower, found->upper));
    }
    q[dof] = value;
  }
  return q;
}

std::vector<std::string> EndEffectorLinks(const SemanticDescription& srdf,
                                          const RobotModel& robot) {
  std::vector<std::string> out;
  std::set<std::string, std::less<>> seen_groups;
  std::vector<std::string> todo;
  for (const auto& e : srdf.end_effectors) todo.push_back(e.group);
  auto add = [&](const std::string& link) {
    if (std::find(out.begin(), out.end(), link) == out.end()) out.push_back(link);
  };
  while (!todo.empty()) {
    const std::string name = todo.back();
    todo.pop_back();
    const SrdfGroup* g = srdf.FindGroup(name);
    if (g == nullptr || !seen_groups.insert(name).second) continue;
    for (const auto& l : g->links) add(l);
    for (const auto& jn : g->joints) {
      for (const auto& j : robot.joints()) {
        if (j.name == jn) add(robot.links()[static_cast<std::size_t>(j.child_link)].name);
      }
    }
    for (const auto& sub : g->subgroups) todo.push_back(sub);
  }
  return out;
}

void AddDisabledCollisions(const SemanticDescription& srdf, AllowedCollisionMatrix* acm) {
  for (const auto& p : srdf.disabled_collisions) acm->Allow(p.link1, p.link2);
}

}  // namespace robosched::planning
