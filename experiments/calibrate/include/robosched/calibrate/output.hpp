#pragma once
/// @file output.hpp
/// What `robosched calibrate` writes: each calibrated scenario as a small file that extends the
/// scenario it started from, and the JSON report (docs/calibration.md).

#include <string>

#include "robosched/calibrate/fit.hpp"

namespace robosched::calibrate {

/// The text of a calibrated scenario file: a header comment (the command, the fitted values with
/// their uncertainties, the median deviation), `extends: EXTENDS` (a path relative to the file)
/// and the fitted values of `scenario` (robot keys; the whole deploy_areas list when a deploy
/// area parameter was fitted).
std::string CalibratedScenarioText(const FitResult& fit, const Scenario& scenario,
                                   const std::string& extends, const std::string& command);

/// The path of `target` relative to the folder of `file` (both as given, made absolute).
std::string RelativeTo(const std::string& target, const std::string& file);

/// The JSON report: parameters (start, value, sigma or null, bounds, unit), every cell,
/// the median |deviation| and the worst cell.
std::string ReportJson(const FitResult& fit, const std::string& command);

/// A number as the header comments write it (6 significant digits; the values themselves are
/// written with the shortest text that reads back the same).
std::string FormatValue(double v);
/// "value +- sigma unit" or "value +- n/a unit".
std::string FormatFitted(const FittedParameter& p);

}  // namespace robosched::calibrate
