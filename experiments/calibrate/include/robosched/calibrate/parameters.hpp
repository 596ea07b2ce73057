#pragma once
/// @file parameters.hpp
/// The scenario parameters `robosched calibrate` can fit (docs/calibration.md): one registry
/// entry per parameter, named by its scenario key, with its bounds and how to read and set it.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "robosched/sim/scenario.hpp"

namespace robosched::calibrate {

/// One fittable parameter. `name` is the scenario key (robot.grasp_s); in the names of
/// deploy-area parameters the placeholder `ID` stands for a deploy area's id
/// (deploy_areas.ID.x matches deploy_areas.deploy.x).
struct ParameterInfo {
  std::string name;
  double lower = 0, upper = 0;  ///< Bounds (SI units); with `relative`, offsets from the start.
  std::string unit;             ///< "m/s", "s", "m", "rad".
  std::string meaning;          ///< What it is, for --help and the docs.
  bool relative = false;        ///< Bounds are start + lower .. start + upper.
  bool log_spread = false;      ///< The multi-start spreads it log-uniformly (lower > 0).
  /// The value in a scenario; `id` is the deploy area's id (empty for robot parameters).
  std::function<double(const Scenario&, const std::string& id)> get;
  std::function<void(Scenario&, const std::string& id, double value)> set;
};

/// Every fittable parameter, in documentation order.
const std::vector<ParameterInfo>& ParameterRegistry();

/// A parameter named on the command line, resolved: its entry, the deploy area id it is about
/// and its bounds around the starting scenario's value.
struct Parameter {
  std::string name;  ///< As given (deploy_areas.deploy.x).
  std::string id;    ///< Deploy area id; empty for robot parameters.
  const ParameterInfo* info = nullptr;
  double start = 0, lower = 0, upper = 0;
  double Get(const Scenario& s) const { return info->get(s, id); }
  void Set(Scenario& s, double value) const { info->set(s, id, value); }
};

/// Resolves `name` against the registry and the scenarios (a deploy area must exist in every
/// one; the start is the first scenario's value). Throws std::invalid_argument naming the
/// accepted names or the missing deploy area.
Parameter ResolveParameter(std::string_view name, const std::vector<Scenario>& scenarios);

}  // namespace robosched::calibrate
