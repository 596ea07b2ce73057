#include "robosched/behaviors/learning/demo_import.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::learning {
namespace {

struct Row {
  int line = 0;
  std::vector<std::string> cells;
};

std::string Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return std::string(s);
}

/// Header and data rows; blank lines and lines starting with '#' are skipped.
std::vector<Row> SplitCsv(const std::string& text) {
  std::vector<Row> rows;
  std::size_t pos = 0;
  int line = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view l(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    ++line;
    const std::string t = Trim(l);
    if (!t.empty() && t[0] != '#') {
      Row r;
      r.line = line;
      std::size_t start = 0;
      while (true) {
        const std::size_t comma = t.find(',', start);
        r.cells.push_back(Trim(std::string_view(t).substr(
            start, comma == std::string::npos ? std::string::npos : comma - start)));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      rows.push_back(std::move(r));
    }
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return rows;
}

double Number(const std::string& source, const Row& r, std::size_t col, const std::string& name) {
  if (col >= r.cells.size()) {
    throw InputError(source, r.line, name,
                     fmt::format("expected a number, the row has only {} columns", r.cells.size()));
  }
  const std::string& c = r.cells[col];
  double v = 0.0;
  const auto res = std::from_chars(c.data(), c.data() + c.size(), v);
  if (c.empty() || res.ec != std::errc() || res.ptr != c.data() + c.size() || !std::isfinite(v)) {
    throw InputError(source, r.line, name, fmt::format("expected a finite number, got '{}'", c));
  }
  return v;
}

Eigen::Quaterniond Quaternion(const std::string& source, const Row& r, const double q[4],
                              QuaternionOrder order, const std::string& field) {
  Eigen::Quaterniond out = order == QuaternionOrder::kXyzw
                               ? Eigen::Quaterniond(q[3], q[0], q[1], q[2])
                               : Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  const double n = out.norm();
  if (n < 1e-9) throw InputError(source, r.line, field, "quaternion of norm 0");
  if (std::abs(n - 1.0) > 1e-3) {
    throw InputError(source, r.line, field,
                     fmt::format("quaternion of norm {:.6f}, expected a unit quaternion (is "
                                 "the quaternion order right?)",
                                 n));
  }
  out.normalize();
  return out;
}

double Gripper(const std::string& source, const Row& r, std::size_t col) {
  const double g = Number(source, r, col, "gripper");
  if (g < 0.0 || g > 1.0) {
    throw InputError(source, r.line, "gripper", fmt::format("expected 0..1, got {}", g));
  }
  return g;
}

/// The axis letter a quaternion column name states (qx, orientation.x, q_x ...), or 0.
char AxisOf(const std::string& name) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n.size() == 2 && n[0] == 'q') return n[1];
  if (n.size() >= 2 && (n[n.size() - 2] == '.' || n[n.size() - 2] == '_')) return n.back();
  return 0;
}

}  // namespace

Trajectory ParseRosPoseCsv(const std::string& text, const std::string& source,
                           QuaternionOrder order, const std::string& time_column,
                           double time_scale_s) {
  const std::vector<Row> rows = SplitCsv(text);
  if (rows.empty()) throw InputError(source, 1, "header", "empty file, expected a header row");
  const Row& header = rows.front();
  auto find = [&](const std::string& name) -> std::size_t {
    for (std::size_t i = 0; i < header.cells.size(); ++i) {
      if (header.cells[i] == name) return i;
    }
    return header.cells.size();
  };
  const std::size_t tc = find(time_column), xc = find("x"), yc = find("y"), zc = find("z"),
                    gc = find("gripper");
  for (const auto& [col, name] : {std::pair{tc, time_column},
                                  {xc, std::string("x")},
                                  {yc, std::string("y")},
                                  {zc, std::string("z")}}) {
    if (col == header.cells.size()) {
      throw InputError(source, header.line, name,
                       fmt::format("no column '{}' in the header (columns: {})", name,
                                   fmt::join(header.cells, ",")));
    }
  }
  if (zc + 4 >= header.cells.size()) {
    throw InputError(source, header.line, "quaternion",
                     "expected four quaternion columns right after column 'z'");
  }
  const char* expect = order == QuaternionOrder::kXyzw ? "xyzw" : "wxyz";
  for (std::size_t k = 0; k < 4; ++k) {
    const char axis = AxisOf(header.cells[zc + 1 + k]);
    if (axis != 0 && axis != expect[k]) {
      throw InputError(source, header.line, header.cells[zc + 1 + k],
                       fmt::format("the header names quaternion component '{}' here but the "
                                   "stated order is {} (component '{}')",
                                   axis, expect, expect[k]));
    }
  }
  Trajectory out;
  double t0 = 0.0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const Row& r = rows[i];
    if (r.cells.size() != header.cells.size()) {
      throw InputError(source, r.line, "row",
                       fmt::format("expected {} columns as in the header, got {}",
                                   header.cells.size(), r.cells.size()));
    }
    TrajectorySample s;
    const double t = Number(source, r, tc, time_column) * time_scale_s;
    if (i == 1) t0 = t;
    s.t_s = t - t0;
    if (!out.samples.empty() && !(s.t_s > out.samples.back().t_s)) {
      throw InputError(source, r.line, time_column, "times must be strictly increasing");
    }
    s.pose.position = {Number(source, r, xc, "x"), Number(source, r, yc, "y"),
                       Number(source, r, zc, "z")};
    double q[4];
    for (std::size_t k = 0; k < 4; ++k)
      q[k] = Number(source, r, zc + 1 + k, header.cells[zc + 1 + k]);
    s.pose.orientation = Quaternion(source, r, q, order, "quaternion");
    s.gripper = gc < header.cells.size() ? Gripper(source, r, gc) : 0.0;
    out.samples.push_back(s);
  }
  if (out.size() < 2) {
    throw InputError(source, rows.back().line, "rows", "expected at least two samples");
  }
  return out;
}

Trajectory ParseKeyframeCsv(const std::string& text, const std::string& source,
                            QuaternionOrder order, KeyframeInterpolation interpolation,
                            double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw InputError(source, 0, "rate", fmt::format("expected a rate > 0 Hz, got {}", rate_hz));
  }
  const std::vector<Row> rows = SplitCsv(text);
  const std::string expected_header = "t,x,y,z,q1,q2,q3,q4,gripper";
  if (rows.empty() || fmt::format("{}", fmt::join(rows.front().cells, ",")) != expected_header) {
    throw InputError(source, rows.empty() ? 1 : rows.front().line, "header",
                     fmt::format("expected '{}' (q1..q4 in the stated order)", expected_header));
  }
  std::vector<TrajectorySample> keys;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const Row& r = rows[i];
    if (r.cells.size() != 9) {
      throw InputError(source, r.line, "row",
                       fmt::format("expected 9 columns, got {}", r.cells.size()));
    }
    TrajectorySample k;
    k.t_s = Number(source, r, 0, "t");
    if (!keys.empty() && !(k.t_s > keys.back().t_s)) {
      throw InputError(source, r.line, "t", "keyframe times must be strictly increasing");
    }
    k.pose.position = {Number(source, r, 1, "x"), Number(source, r, 2, "y"),
                       Number(source, r, 3, "z")};
    const double q[4] = {Number(source, r, 4, "q1"), Number(source, r, 5, "q2"),
                         Number(source, r, 6, "q3"), Number(source, r, 7, "q4")};
    k.pose.orientation = Quaternion(source, r, q, order, "q1..q4");
    k.gripper = Gripper(source, r, 8);
    keys.push_back(k);
  }
  if (keys.size() < 2) {
    throw InputError(source, rows.back().line, "rows", "expected at least two keyframes");
  }
  const double t_first = keys.front().t_s, t_last = keys.back().t_s;
  const double span = (t_last - t_first) * rate_hz;
  if (span > 1e8) {
    throw InputError(source, 0, "rate",
                     fmt::format("{:.0f} samples at {} Hz: too many (at most 1e8)", span, rate_hz));
  }
  const auto count = static_cast<std::uint64_t>(std::floor(span + 1e-9));
  Trajectory out;
  out.samples.reserve(count + 2);
  std::size_t seg = 0;
  for (std::uint64_t i = 0; i <= count + 1; ++i) {
    double t = t_first + static_cast<double>(i) / rate_hz;
    if (i == count + 1) {
      if (t_last - (t_first + static_cast<double>(count) / rate_hz) <= 1e-9) break;
      t = t_last;
    }
    t = std::min(t, t_last);
    while (seg + 2 < keys.size() && t >= keys[seg + 1].t_s) ++seg;
    const TrajectorySample& a = keys[seg];
    const TrajectorySample& b = keys[seg + 1];
    const double tau = std::clamp((t - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0);
    const double s = interpolation == KeyframeInterpolation::kLinear
                         ? tau
                         : tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    TrajectorySample smp;
    smp.t_s = t - t_first;
    smp.pose.position = a.pose.position + s * (b.pose.position - a.pose.position);
    smp.pose.orientation = a.pose.orientation.slerp(s, b.pose.orientation).normalized();
    smp.gripper = tau >= 1.0 ? b.gripper : a.gripper;
    out.samples.push_back(smp);
  }
  return out;
}

}  // namespace robosched::learning
