#include "robosched/behaviors/learning/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

// Exactness note: this file is compiled with -ffp-contract=off and -fno-math-errno (see
// behaviors/learning.cmake) so that the vectorized rows and the scalar reference perform the
// same IEEE operations; -fno-math-errno only lets std::sqrt vectorize, it changes no value.

namespace robosched::learning {

SampleSet SampleSet::From(const Trajectory& trajectory) {
  SampleSet s;
  const std::size_t n = trajectory.size();
  s.t.resize(n);
  s.x.resize(n);
  s.y.resize(n);
  s.z.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const auto& smp = trajectory.samples[j];
    s.t[j] = smp.t_s;
    s.x[j] = smp.pose.position.x();
    s.y[j] = smp.pose.position.y();
    s.z[j] = smp.pose.position.z();
  }
  return s;
}

void DistanceFunction::Row(const ReferenceFrame& f, const SampleSet& s, std::size_t begin,
                           std::size_t end, double* out) const {
  for (std::size_t j = begin; j < end; ++j) out[j - begin] = (*this)(f, s, j);
}

bool DistanceFunction::SquaredRow(const ReferenceFrame&, const SampleSet&, std::size_t, std::size_t,
                                  double*) const {
  return false;
}

namespace {
// Same IEEE operations with SSE2 or AVX2 (no FMA: -ffp-contract=off), so results are identical.
[[gnu::target_clones("avx2", "default")]] void SquaredDistances(
    const double* __restrict x, const double* __restrict y, const double* __restrict z, double ox,
    double oy, double oz, std::size_t len, double* __restrict out) {
  for (std::size_t k = 0; k < len; ++k) {
    const double dx = x[k] - ox;
    const double dy = y[k] - oy;
    const double dz = z[k] - oz;
    out[k] = dx * dx + dy * dy + dz * dz;
  }
}
}  // namespace

bool EuclideanDistance::SquaredRow(const ReferenceFrame& f, const SampleSet& s, std::size_t begin,
                                   std::size_t end, double* out) const {
  SquaredDistances(s.x.data() + begin, s.y.data() + begin, s.z.data() + begin, f.origin.x(),
                   f.origin.y(), f.origin.z(), end - begin, out);
  return true;
}

double EuclideanDistance::operator()(const ReferenceFrame& f, const SampleSet& s,
                                     std::size_t j) const {
  const double dx = s.x[j] - f.origin.x();
  const double dy = s.y[j] - f.origin.y();
  const double dz = s.z[j] - f.origin.z();
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void EuclideanDistance::Row(const ReferenceFrame& f, const SampleSet& s, std::size_t begin,
                            std::size_t end, double* __restrict out) const {
  const double ox = f.origin.x(), oy = f.origin.y(), oz = f.origin.z();
  const double* __restrict x = s.x.data() + begin;
  const double* __restrict y = s.y.data() + begin;
  const double* __restrict z = s.z.data() + begin;
  const std::size_t len = end - begin;
  for (std::size_t k = 0; k < len; ++k) {
    const double dx = x[k] - ox;
    const double dy = y[k] - oy;
    const double dz = z[k] - oz;
    out[k] = std::sqrt(dx * dx + dy * dy + dz * dz);
  }
}

double TemporalDistance::operator()(const ReferenceFrame& f, const SampleSet& s,
                                    std::size_t j) const {
  return EuclideanDistance{}(f, s, j) + weight_ * std::abs(s.t[j] - f.time_s);
}

void TemporalDistance::Row(const ReferenceFrame& f, const SampleSet& s, std::size_t begin,
                           std::size_t end, double* __restrict out) const {
  // The spatial part, then the same sum as operator(): bit-identical to it.
  EuclideanDistance{}.Row(f, s, begin, end, out);
  const double ot = f.time_s;
  const double w = weight_;
  const double* __restrict t = s.t.data() + begin;
  const std::size_t len = end - begin;
  for (std::size_t k = 0; k < len; ++k) out[k] += w * std::abs(t[k] - ot);
}

void SetClosestApproachTimes(std::vector<ReferenceFrame>& frames, const SampleSet& samples) {
  const EuclideanDistance euclid;
  for (auto& f : frames) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < samples.size(); ++j) {
      const double d = euclid(f, samples, j);
      if (d < best) {
        best = d;
        f.time_s = samples.t[j];
      }
    }
  }
}

double WeightMatrix::operator()(std::size_t i, std::size_t j) const {
  const int fi = static_cast<int>(i);
  if (preceding[j] == subsequent[j]) return preceding[j] == fi ? 1.0 : 0.0;
  return (preceding[j] == fi ? 0.5 : 0.0) + (subsequent[j] == fi ? 0.5 : 0.0);
}

namespace {
/// bv = min(bv, row) elementwise; bi = fi where row < bv (so equal values keep the lower index).
[[gnu::noinline, gnu::target_clones("avx2", "default")]] void MinPass(const double* __restrict row,
                                                                      double* __restrict bv,
                                                                      double* __restrict bi,
                                                                      double fi, std::size_t len) {
  for (std::size_t k = 0; k < len; ++k) {
    // Written without a branch so that it vectorizes; exact, as indices are small integers.
    const double r = row[k], b = bv[k];
    const double take = r < b ? 1.0 : 0.0;
    bv[k] = std::min(b, r);  // b unless r < b
    bi[k] = bi[k] + take * (fi - bi[k]);
  }
}
}  // namespace

SegmentationMatrix ComputeSegmentationMatrix(const std::vector<ReferenceFrame>& frames,
                                             const SampleSet& samples,
                                             const DistanceFunction& distance) {
  const std::size_t m = frames.size();
  const std::size_t n = samples.size();
  if (m == 0) throw std::invalid_argument("segmentation needs at least one reference frame");
  SegmentationMatrix u;
  u.m = m;
  u.n = n;
  u.frame.assign(n, kNoFrame);
  // Blocks of samples keep the m rows in cache (m x kBlock doubles). A row holds distances, or
  // squared distances when the distance offers them (then d = sqrt(row), as the reference has it).
  constexpr std::size_t kBlock = 1024;
  std::vector<double> rows(m * kBlock);
  std::vector<double> best_v(kBlock), best_i(kBlock), bound(kBlock), count(kBlock);
  bool squared = true;
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t len = std::min(kBlock, n - start);
    for (std::size_t i = 0; i < m; ++i) {
      double* row = rows.data() + i * kBlock;
      if (i == 0 && start == 0) {
        squared = distance.SquaredRow(frames[i], samples, start, start + len, row);
        if (!squared) distance.Row(frames[i], samples, start, start + len, row);
      } else if (squared) {
        distance.SquaredRow(frames[i], samples, start, start + len, row);
      } else {
        distance.Row(frames[i], samples, start, start + len, row);
      }
    }
    auto dist_of = [&](std::size_t i, std::size_t k) {
      const double v = rows[i * kBlock + k];
      return squared ? std::sqrt(v) : v;
    };
    // Pass 1: smallest row value, lowest index on equality (branch-free, vectorizable). sqrt is
    // monotone, so this is also the smallest distance.
    double* __restrict bv = best_v.data();
    double* __restrict bi = best_i.data();
    std::copy_n(rows.data(), len, bv);
    std::fill_n(bi, len, 0.0);
    for (std::size_t i = 1; i < m; ++i) {
      MinPass(rows.data() + i * kBlock, bv, bi, static_cast<double>(i), len);
    }
    // Pass 2: how many frames lie within a generous tolerance (1e-12 relative to 1 + d) of the
    // smallest distance. Only there can r = 1 / (1 + d) round two distances to the same
    // relevance; those columns are decided exactly as the reference does (largest r, lowest
    // index). In the squared domain the bound is squared and widened by a further 1e-12.
    double* __restrict bnd = bound.data();
    double* __restrict cnt = count.data();
    if (squared) {
      for (std::size_t k = 0; k < len; ++k) {
        const double d = std::sqrt(bv[k]);
        const double b = d + 1e-12 * (1.0 + d);
        bnd[k] = b * b * (1.0 + 1e-12);
      }
    } else {
      for (std::size_t k = 0; k < len; ++k) bnd[k] = bv[k] + 1e-12 * (1.0 + bv[k]);
    }
    std::fill_n(cnt, len, 0.0);
    for (std::size_t i = 0; i < m; ++i) {
      const double* __restrict row = rows.data() + i * kBlock;
      for (std::size_t k = 0; k < len; ++k) cnt[k] += row[k] <= bnd[k] ? 1.0 : 0.0;
    }
    // Pass 3: assignment and threshold.
    for (std::size_t k = 0; k < len; ++k) {
      std::size_t chosen = static_cast<std::size_t>(bi[k]);
      if (cnt[k] > 1.0) {
        double best_r = -1.0;
        for (std::size_t i = 0; i < m; ++i) {
          const double r = 1.0 / (1.0 + dist_of(i, k));
          if (r > best_r) {
            best_r = r;
            chosen = i;
          }
        }
      }
      if (dist_of(chosen, k) < frames[chosen].d_max_m)
        u.frame[start + k] = static_cast<int>(chosen);
    }
  }
  return u;
}

WeightMatrix ComputeWeightMatrix(const SegmentationMatrix& u) {
  WeightMatrix w;
  w.m = u.m;
  w.n = u.n;
  w.preceding.assign(u.n, kNoFrame);
  w.subsequent.assign(u.n, kNoFrame);
  // Nearest assigned column after each column (backward pass).
  int next = kNoFrame;
  for (std::size_t j = u.n; j-- > 0;) {
    if (u.frame[j] != kNoFrame) next = u.frame[j];
    w.subsequent[j] = next;
  }
  if (next == kNoFrame) {
    throw std::invalid_argument(
        "no demonstration sample lies inside the hull of any reference frame (all columns of U "
        "are zero); check the hull radii");
  }
  int prev = kNoFrame;
  for (std::size_t j = 0; j < u.n; ++j) {
    if (u.frame[j] != kNoFrame) {
      prev = u.frame[j];
      w.preceding[j] = w.subsequent[j] = prev;
    } else if (prev == kNoFrame) {
      w.preceding[j] = w.subsequent[j];  // before the first assigned column: its frame
    } else if (w.subsequent[j] == kNoFrame) {
      w.preceding[j] = w.subsequent[j] = prev;  // detach: the last referenced frame
    } else {
      w.preceding[j] = prev;  // transfer: 0.5 u_p + 0.5 u_s (one frame if u_p == u_s)
    }
  }
  return w;
}

std::vector<Segment> ExtractSegments(const WeightMatrix& w) {
  std::vector<Segment> out;
  for (std::size_t j = 0; j < w.n; ++j) {
    const int p = w.preceding[j], s = w.subsequent[j];
    if (!out.empty() && out.back().frame == p && out.back().to_frame == s) {
      out.back().end = j + 1;
      continue;
    }
    Segment seg;
    seg.kind = p == s ? Segment::Kind::kObject : Segment::Kind::kTransfer;
    seg.begin = j;
    seg.end = j + 1;
    seg.frame = p;
    seg.to_frame = s;
    out.push_back(seg);
  }
  return out;
}

Segmentation SegmentDemonstration(const std::vector<ReferenceFrame>& frames,
                                  const SampleSet& samples, const DistanceFunction& distance) {
  Segmentation s;
  s.u = ComputeSegmentationMatrix(frames, samples, distance);
  s.w = ComputeWeightMatrix(s.u);
  s.segments = ExtractSegments(s.w);
  return s;
}

Segmentation SegmentDemonstration(const std::vector<ReferenceFrame>& frames,
                                  const SampleSet& samples) {
  return SegmentDemonstration(frames, samples, EuclideanDistance());
}

namespace reference {

RelevanceMatrix Relevance(const std::vector<ReferenceFrame>& frames, const SampleSet& samples,
                          const DistanceFunction& distance) {
  RelevanceMatrix r;
  r.m = frames.size();
  r.n = samples.size();
  r.r.resize(r.m * r.n);
  for (std::size_t i = 0; i < r.m; ++i) {
    for (std::size_t j = 0; j < r.n; ++j) {
      r.r[i * r.n + j] = 1.0 / (1.0 + distance(frames[i], samples, j));
    }
  }
  return r;
}

DenseMatrix Segmentation(const std::vector<ReferenceFrame>& frames, const SampleSet& samples,
                         const DistanceFunction& distance) {
  const RelevanceMatrix r = Relevance(frames, samples, distance);
  DenseMatrix u{r.m, r.n, std::vector<double>(r.m * r.n, 0.0)};
  for (std::size_t j = 0; j < r.n; ++j) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < r.m; ++i) {
      if (r(i, j) > r(best, j)) best = i;  // highest relevance; ties keep the lowest index
    }
    if (distance(frames[best], samples, j) < frames[best].d_max_m) u.v[best * r.n + j] = 1.0;
  }
  return u;
}

namespace {
double ColumnSum(const DenseMatrix& a, std::size_t c) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.m; ++i) s += a(i, c);
  return s;
}
}  // namespace

DenseMatrix Weights(const DenseMatrix& u) {
  DenseMatrix w{u.m, u.n, std::vector<double>(u.m * u.n, 0.0)};
  for (std::size_t c = 0; c < u.n; ++c) {
    if (ColumnSum(u, c) == 1.0) {
      for (std::size_t i = 0; i < u.m; ++i) w.v[i * u.n + c] = u(i, c);
      continue;
    }
    std::optional<std::size_t> p, s;
    for (std::size_t k = c; k-- > 0;) {
      if (ColumnSum(u, k) == 1.0) {
        p = k;
        break;
      }
    }
    for (std::size_t k = c + 1; k < u.n; ++k) {
      if (ColumnSum(u, k) == 1.0) {
        s = k;
        break;
      }
    }
    for (std::size_t i = 0; i < u.m; ++i) {
      double v = 0.0;
      if (p && s) {
        v = 0.5 * u(i, *p) + 0.5 * u(i, *s);
      } else if (p) {
        v = u(i, *p);
      } else if (s) {
        v = u(i, *s);
      }
      w.v[i * u.n + c] = v;
    }
  }
  return w;
}

std::vector<Segment> Segments(const DenseMatrix& w) {
  std::vector<Segment> out;
  auto same_column = [&](std::size_t a, std::size_t b) {
    for (std::size_t i = 0; i < w.m; ++i) {
      if (w(i, a) != w(i, b)) return false;
    }
    return true;
  };
  for (std::size_t j = 0; j < w.n; ++j) {
    if (!out.empty() && same_column(out.back().begin, j)) {
      out.back().end = j + 1;
      continue;
    }
    Segment seg;
    seg.begin = j;
    seg.end = j + 1;
    std::vector<int> frames;
    for (std::size_t i = 0; i < w.m; ++i) {
      if (w(i, j) == 1.0) {
        frames = {static_cast<int>(i), static_cast<int>(i)};
      } else if (w(i, j) == 0.5) {
        frames.push_back(static_cast<int>(i));
      }
    }
    if (frames.size() != 2) throw std::logic_error("reference: column without a frame");
    if (frames[0] == frames[1]) {
      seg.kind = Segment::Kind::kObject;
    } else {
      seg.kind = Segment::Kind::kTransfer;
      // The run before a transfer is the object segment of its preceding frame.
      if (!out.empty() && out.back().to_frame == frames[1]) std::swap(frames[0], frames[1]);
    }
    seg.frame = frames[0];
    seg.to_frame = frames[1];
    out.push_back(seg);
  }
  return out;
}

}  // namespace reference
}  // namespace robosched::learning
