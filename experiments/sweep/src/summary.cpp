#include "robosched/sweep/summary.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include "robosched/common/csv_writer.hpp"
#include "robosched/sweep/results.hpp"

namespace robosched::sweep {

double StudentT975(int df) {
  static const double kTable[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                    2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                    2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                    2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return std::nan("");
  if (df <= 30) return kTable[df - 1];
  const double z = 1.959963984540054, n = df;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * n * n * n);
}

namespace {

/// Welford's running mean and variance.
struct Moments {
  std::uint64_t n = 0;
  double mean = 0.0, m2 = 0.0;
  void Add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d * (x - mean);
  }
  double sd() const { return n > 1 ? std::sqrt(m2 / static_cast<double>(n - 1)) : 0.0; }
  double half_width() const {
    return n > 1 ? StudentT975(static_cast<int>(std::min<std::uint64_t>(n - 1, 1u << 30))) * sd() /
                       std::sqrt(static_cast<double>(n))
                 : 0.0;
  }
};

struct Group {
  std::vector<std::string> key;
  std::uint64_t rows = 0, failed = 0;
  std::vector<Moments> m;
};

std::string Alias(const std::string& c) {
  static const std::map<std::string, std::string> kAlias = {{"quantum", "quantum_s"},
                                                            {"speed", "speed_factor"},
                                                            {"switch_cost", "switch_cost_factor"},
                                                            {"flow", "mean_flow_s"},
                                                            {"wait", "mean_wait_s"},
                                                            {"total", "total_s"},
                                                            {"switches", "context_switches"}};
  auto it = kAlias.find(c);
  return it == kAlias.end() ? c : it->second;
}

/// A metric of a completed run: a finite number (a nan or text would spoil every mean).
double Metric(const std::string& v, const std::string& column, const std::string& where) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end != v.c_str() + v.size() || !std::isfinite(x)) {
    throw std::runtime_error(
        fmt::format("{}: field '{}': expected a finite number in a completed run, got '{}'", where,
                    column, v.size() > 80 ? v.substr(0, 77) + "..." : v));
  }
  return x;
}

}  // namespace

std::string Summarize(const std::string& path, const SummaryOptions& options) {
  std::vector<std::string> by, metrics;
  for (const auto& b : options.by) by.push_back(Alias(b));
  for (const auto& m : options.metrics) metrics.push_back(Alias(m));
  if (metrics.empty()) metrics = {"total_s", "mean_flow_s", "mean_wait_s", "context_switches"};
  std::vector<std::size_t> by_col, metric_col;
  std::size_t outcome_col = 0;
  std::vector<Group> groups;
  std::map<std::vector<std::string>, std::size_t> index;
  std::vector<std::string> key;
  auto find = [](const std::vector<std::string>& header, const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    throw std::runtime_error(
        fmt::format("no column '{}' in the results (columns: {})", name, fmt::join(header, ", ")));
  };
  ReadResults(
      path, options.sweep,
      [&](const std::vector<std::string>& header) {
        for (const auto& b : by) by_col.push_back(find(header, b));
        for (const auto& m : metrics) metric_col.push_back(find(header, m));
        outcome_col = find(header, "outcome");
      },
      [&](const std::vector<std::string>& f, const std::string& where) {
        key.clear();
        for (std::size_t c : by_col) key.push_back(f.at(c).empty() ? "-" : f.at(c));
        auto [it, fresh] = index.try_emplace(key, groups.size());
        if (fresh) groups.push_back({key, 0, 0, std::vector<Moments>(metrics.size())});
        Group& g = groups[it->second];
        ++g.rows;
        if (f.at(outcome_col) != "completed") {
          ++g.failed;
          return;
        }
        for (std::size_t i = 0; i < metric_col.size(); ++i) {
          const std::string& v = f.at(metric_col[i]);
          if (!v.empty()) g.m[i].Add(Metric(v, metrics[i], where));
        }
      });
  std::string out;
  if (options.format == "csv") {
    CsvWriter csv;
    for (const auto& b : by) csv.Field(b);
    csv.Field("n").Field("failed");
    for (const auto& m : metrics) {
      for (const char* stat : {"_mean", "_sd", "_ci95_lo", "_ci95_hi"}) csv.Field(m + stat);
    }
    csv.EndRow();
    for (const auto& g : groups) {
      for (const auto& k : g.key) csv.Field(k);
      csv.Field(g.rows - g.failed).Field(g.failed);
      for (const auto& m : g.m) {
        const double h = m.half_width();
        csv.Fixed(m.mean, 6).Fixed(m.sd(), 6).Fixed(m.mean - h, 6).Fixed(m.mean + h, 6);
      }
      csv.EndRow();
    }
    return csv.Take();
  }
  std::vector<std::size_t> width;
  for (std::size_t i = 0; i < by.size(); ++i) {
    std::size_t w = by[i].size();
    for (const auto& g : groups) w = std::max(w, g.key[i].size());
    width.push_back(w);
  }
  out += fmt::format(
      "{} rows in {} groups; mean, sample sd and 95 % interval of the mean\n",
      [&] {
        std::uint64_t n = 0;
        for (const auto& g : groups) n += g.rows;
        return n;
      }(),
      groups.size());
  for (std::size_t mi = 0; mi < metrics.size(); ++mi) {
    out += fmt::format("\n{}\n", metrics[mi]);
    for (std::size_t i = 0; i < by.size(); ++i) out += fmt::format("{:<{}}  ", by[i], width[i]);
    out += fmt::format("{:>7} {:>6} {:>14} {:>12} {:>14} {:>14}\n", "n", "failed", "mean", "sd",
                       "ci95_lo", "ci95_hi");
    for (const auto& g : groups) {
      for (std::size_t i = 0; i < by.size(); ++i)
        out += fmt::format("{:<{}}  ", g.key[i], width[i]);
      const Moments& m = g.m[mi];
      const double h = m.half_width();
      out += fmt::format("{:>7} {:>6} {:>14.3f} {:>12.3f} {:>14.3f} {:>14.3f}\n", m.n, g.failed,
                         m.mean, m.sd(), m.mean - h, m.mean + h);
    }
  }
  return out;
}

}  // namespace robosched::sweep
