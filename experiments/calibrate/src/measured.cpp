#include "robosched/calibrate/measured.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/common/csv_writer.hpp"
#include "robosched/scheduler/policy.hpp"

namespace robosched::calibrate {

const char* ColumnName(Metric m) {
  switch (m) {
    case Metric::kWait:
      return "wait_s";
    case Metric::kPerProcess:
      return "per_process_s";
    case Metric::kSwitches:
      return "switches";
    case Metric::kTotal:
      break;
  }
  return "total_s";
}

std::string MeasuredRun::Label() const {
  std::string s = fmt::format("setting {} {}", setting, scheduler);
  if (scheduler == "rr") s += fmt::format("({:g})", quantum_s);
  return s;
}

namespace {

constexpr const char* kColumns =
    "setting, scheduler, quantum_s, total_s, wait_s, per_process_s, switches";

/// A number in C syntax (nan and inf included, to be refused by the caller); nullopt otherwise.
std::optional<double> Number(const std::string& text) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return v;
}

}  // namespace

MeasuredRuns ParseMeasuredRuns(const std::string& text, const std::string& source) {
  MeasuredRuns out;
  out.source = source;
  std::istringstream in(text);
  std::string record;
  int line = 0, next_line = 1;
  // Column index of each field in the file: -1 setting, -2 scheduler, -3 quantum, else Metric.
  std::vector<int> layout;
  std::map<std::tuple<int, std::string, double>, int> seen;
  const auto fields_of = [&](const std::string& r) {
    try {
      return SplitCsvRecord(r);
    } catch (const std::invalid_argument& e) {
      throw InputError(source, line, "", e.what());
    }
  };
  while (ReadCsvRecord(in, record)) {
    line = next_line;
    next_line += 1 + static_cast<int>(std::count(record.begin(), record.end(), '\n'));
    if (!record.empty() && record.back() == '\r') record.pop_back();
    if (record.empty()) continue;
    const std::vector<std::string> fields = fields_of(record);
    if (layout.empty()) {
      bool has_setting = false, has_scheduler = false;
      for (const std::string& name : fields) {
        int col = 0;
        if (name == "setting") {
          col = -1;
        } else if (name == "scheduler") {
          col = -2;
        } else if (name == "quantum_s") {
          col = -3;
        } else {
          col = -100;
          for (const Metric m : kMetrics)
            if (name == ColumnName(m)) col = static_cast<int>(m);
          if (col == -100)
            throw InputError(
                source, line, name,
                fmt::format("unknown column; expected {}, got {}", kColumns, input::Quote(name)));
        }
        if (std::find(layout.begin(), layout.end(), col) != layout.end())
          throw InputError(source, line, name, "expected each column once, got it twice");
        layout.push_back(col);
        has_setting = has_setting || col == -1;
        has_scheduler = has_scheduler || col == -2;
      }
      for (const auto& [has, name] :
           {std::pair{has_setting, "setting"}, {has_scheduler, "scheduler"}})
        if (!has) throw InputError(source, line, name, "missing required column");
      for (const Metric m : kMetrics)
        if (std::find(layout.begin(), layout.end(), static_cast<int>(m)) != layout.end())
          out.columns.push_back(m);
      if (out.columns.empty())
        throw InputError(source, line, "total_s",
                         "expected at least one measured column (total_s, wait_s, "
                         "per_process_s, switches), got none");
      continue;
    }
    if (fields.size() != layout.size())
      throw InputError(
          source, line, "",
          fmt::format("expected {} fields (as the header), got {}", layout.size(), fields.size()));
    MeasuredRun run;
    run.line = line;
    bool has_quantum = false, measured = false;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string& f = fields[i];
      const int col = layout[i];
      if (col == -1) {
        const auto v = Number(f);
        if (!v || *v != std::floor(*v) || *v < 1 || *v > 1e6)
          throw InputError(source, line, "setting",
                           "expected a scenario number 1, 2, ..., got " + input::Quote(f));
        run.setting = static_cast<int>(*v);
      } else if (col == -2) {
        bool known = false;
        for (const char* n : kPolicyNames) known = known || f == n;
        if (!known)
          throw InputError(source, line, "scheduler",
                           fmt::format("expected one of {}, got {}", fmt::join(kPolicyNames, ", "),
                                       input::Quote(f)));
        run.scheduler = f;
      } else if (col == -3) {
        if (f.empty()) continue;
        const auto v = Number(f);
        if (!v || !std::isfinite(*v) || !(*v >= input::kMinQuantumS) || *v > 1e9)
          throw InputError(source, line, "quantum_s",
                           "expected a finite number of seconds > 0, got " + input::Quote(f));
        run.quantum_s = *v;
        has_quantum = true;
      } else {
        if (f.empty()) continue;
        const auto m = static_cast<Metric>(col);
        const auto v = Number(f);
        if (m == Metric::kSwitches) {
          if (!v || !std::isfinite(*v) || *v < 0 || *v != std::floor(*v) || *v > 1e9)
            throw InputError(source, line, ColumnName(m),
                             "expected a whole number >= 0, got " + input::Quote(f));
        } else if (!v || !std::isfinite(*v) || !(*v > 0) || *v > 1e9) {
          throw InputError(source, line, ColumnName(m),
                           "expected a finite number of seconds > 0, got " + input::Quote(f));
        }
        run.values[static_cast<std::size_t>(col)] = *v;
        measured = true;
      }
    }
    if (run.scheduler == "rr" && !has_quantum)
      throw InputError(source, line, "quantum_s", "expected a quantum > 0 for rr, got none");
    if (run.scheduler != "rr" && has_quantum)
      throw InputError(source, line, "quantum_s",
                       fmt::format("expected no quantum for {} (only rr has one), got {}",
                                   run.scheduler, run.quantum_s));
    if (!measured)
      throw InputError(source, line, "", "expected at least one measured value in a row, got none");
    const auto [it, inserted] =
        seen.emplace(std::tuple{run.setting, run.scheduler, run.quantum_s}, line);
    if (!inserted)
      throw InputError(source, line, "scheduler",
                       fmt::format("expected each run once, got {} again (first on line {})",
                                   run.Label(), it->second));
    out.runs.push_back(std::move(run));
  }
  if (layout.empty())
    throw InputError(source, 1, "setting", "expected a header line, got an empty file");
  if (out.runs.empty())
    throw InputError(source, next_line - 1, "", "expected at least one measured run, got none");
  return out;
}

MeasuredRuns ReadMeasuredRuns(const std::string& path) {
  return ParseMeasuredRuns(input::ReadTextFile(path, input::kTrajectoryCsvLimits), path);
}

}  // namespace robosched::calibrate
