#include "robosched/calibrate/output.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <map>

#include "robosched/common/json_writer.hpp"

namespace robosched::calibrate {

std::string FormatValue(double v) { return fmt::format("{:.6g}", v); }

std::string FormatFitted(const FittedParameter& p) {
  return fmt::format("{} +- {} {}", FormatValue(p.value),
                     p.sigma ? FormatValue(*p.sigma) : std::string("n/a"), p.unit);
}

std::string RelativeTo(const std::string& target, const std::string& file) {
  namespace fs = std::filesystem;
  const fs::path t = fs::absolute(target).lexically_normal();
  const fs::path dir = fs::absolute(file).lexically_normal().parent_path();
  return t.lexically_relative(dir).generic_string();
}

namespace {

std::string Summary(const FitResult& fit) {
  std::size_t timing = 0;
  for (const Cell& c : fit.cells) timing += c.timing ? 1 : 0;
  std::string s = fmt::format("median |sim/measured - 1| over {} timing cells: {:.3f}", timing,
                              fit.median_abs_deviation);
  if (fit.worst) {
    const Cell& w = fit.cells[*fit.worst];
    s += fmt::format("; worst: {} {:+.3f}", w.label, w.Deviation());
  }
  return s;
}

std::string Pose(const robosched::Pose& p) {
  const auto& q = p.orientation;
  return fmt::format("{{position: [{}, {}, {}], orientation: [{}, {}, {}, {}]}}", p.position.x(),
                     p.position.y(), p.position.z(), q.w(), q.x(), q.y(), q.z());
}

}  // namespace

std::string CalibratedScenarioText(const FitResult& fit, const Scenario& scenario,
                                   const std::string& extends, const std::string& command) {
  std::string out = "# Calibrated by robosched calibrate (docs/calibration.md):\n";
  out += "#   " + command + "\n";
  out += "# Fitted values (+- one standard deviation):\n";
  for (const FittedParameter& p : fit.parameters)
    out += fmt::format("#   {} = {}\n", p.name, FormatFitted(p));
  out += "# " + Summary(fit) + "\n";
  out += "extends: " + extends + "\n";
  // robot.* keys in one map; a deploy-area parameter rewrites the whole deploy_areas list
  // (lists replace, they do not merge).
  std::string robot;
  bool deploy = false;
  for (const FittedParameter& p : fit.parameters) {
    if (p.name.starts_with("robot.")) {
      robot += fmt::format("  {}: {}\n", p.name.substr(6), p.value);
    } else if (p.name.starts_with("deploy_areas.")) {
      deploy = true;
    }
  }
  if (!robot.empty()) out += "robot:\n" + robot;
  if (deploy) {
    out += "deploy_areas:\n";
    for (const DeployArea& a : scenario.deploy_areas) {
      out += fmt::format("  - {{id: {}, pose: {}, slots: {}, pitch_m: {}, stack: {}", a.id,
                         Pose(a.pose), a.slots, a.pitch_m, a.stack);
      if (a.surface_z_m) out += fmt::format(", surface_z_m: {}", *a.surface_z_m);
      out += "}\n";
    }
  }
  return out;
}

std::string ReportJson(const FitResult& fit, const std::string& command) {
  Json doc = Json::object();
  doc["command"] = command;
  Json params = Json::array();
  for (const FittedParameter& p : fit.parameters) {
    params.push_back(Json{{"name", p.name},
                          {"unit", p.unit},
                          {"start", p.start},
                          {"value", p.value},
                          {"sigma", p.sigma ? Json(*p.sigma) : Json(nullptr)},
                          {"lower", p.lower},
                          {"upper", p.upper}});
  }
  doc["parameters"] = params;
  doc["cost"] = fit.cost;
  doc["starts"] = fit.starts;
  doc["best_start"] = fit.best_start;
  Json cells = Json::array();
  for (const Cell& c : fit.cells) {
    cells.push_back(Json{{"cell", c.label},
                         {"measured", c.measured},
                         {"simulated", c.simulated},
                         {"deviation", c.Deviation()},
                         {"residual", c.residual},
                         {"timing", c.timing}});
  }
  doc["cells"] = cells;
  doc["median_abs_deviation"] = fit.median_abs_deviation;
  if (fit.worst) {
    const Cell& w = fit.cells[*fit.worst];
    doc["worst"] = Json{{"cell", w.label}, {"deviation", w.Deviation()}};
  } else {
    doc["worst"] = nullptr;
  }
  JsonLayout layout;
  layout.break_top_level = true;
  layout.broken_arrays = {"parameters", "cells"};
  return WriteJson(doc, layout);
}

}  // namespace robosched::calibrate
