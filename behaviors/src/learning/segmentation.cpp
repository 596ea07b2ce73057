#include "robosched/behaviors/learning/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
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

/// Any distance function: blocks of rows (distances, or squared distances when offered), then
/// the smallest value, the near-tie count and the threshold per column.
SegmentationMatrix GenericSegmentationMatrix(const std::vector<ReferenceFrame>& frames,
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

// The Euclidean fast path: one fused pass over all frames per tile of 8 samples, kept in
// registers (GCC/Clang vector extensions: 4 doubles, AVX2 or two SSE2 halves), no row of
// distances stored. Per sample it keeps the smallest squared distance (lowest index on equality,
// as MinPass), the second smallest value and the index of the smallest.
using V4 = double __attribute__((vector_size(32)));
constexpr std::size_t kTile = 8;     // two vectors
constexpr std::size_t kChunk = 512;  // samples whose minima are buffered before the threshold
constexpr int kNearTie = -2;         ///< Column to be decided by the exact relevance comparison.

struct FrameTable {
  std::vector<double> ox, oy, oz, dmax;
};

/// Samples [0, len), len a multiple of kTile and at most kChunk: best / second / index per
/// sample, then frame[k] = kNoFrame, the frame index, or kNearTie when another frame lies within
/// the tolerance of the nearest one (see GenericSegmentationMatrix). Returns the kNearTie count.
[[gnu::target_clones("avx2", "default")]] std::size_t NearestFrameChunk(
    const double* __restrict x, const double* __restrict y, const double* __restrict z,
    std::size_t len, const FrameTable& ft, int* __restrict frame) {
  double best[kChunk], second[kChunk], index[kChunk];
  const std::size_t m = ft.ox.size();
  const double* __restrict ox = ft.ox.data();
  const double* __restrict oy = ft.oy.data();
  const double* __restrict oz = ft.oz.data();
  for (std::size_t k = 0; k < len; k += kTile) {
    V4 x0, x1, y0, y1, z0, z1;  // unaligned loads
    std::memcpy(&x0, x + k, sizeof x0);
    std::memcpy(&x1, x + k + 4, sizeof x1);
    std::memcpy(&y0, y + k, sizeof y0);
    std::memcpy(&y1, y + k + 4, sizeof y1);
    std::memcpy(&z0, z + k, sizeof z0);
    std::memcpy(&z1, z + k + 4, sizeof z1);
    V4 b0, b1;
    {
      const V4 fx = ox[0] + V4{}, fy = oy[0] + V4{}, fz = oz[0] + V4{};
      const V4 dx0 = x0 - fx, dy0 = y0 - fy, dz0 = z0 - fz;
      const V4 dx1 = x1 - fx, dy1 = y1 - fy, dz1 = z1 - fz;
      b0 = dx0 * dx0 + dy0 * dy0 + dz0 * dz0;
      b1 = dx1 * dx1 + dy1 * dy1 + dz1 * dz1;
    }
    V4 s0 = std::numeric_limits<double>::infinity() + V4{}, s1 = s0;
    V4 i0 = V4{}, i1 = i0;
    for (std::size_t i = 1; i < m; ++i) {
      const V4 fx = ox[i] + V4{}, fy = oy[i] + V4{}, fz = oz[i] + V4{};
      const V4 fi = static_cast<double>(i) + V4{};
      const V4 dx0 = x0 - fx, dy0 = y0 - fy, dz0 = z0 - fz;
      const V4 dx1 = x1 - fx, dy1 = y1 - fy, dz1 = z1 - fz;
      const V4 d0 = dx0 * dx0 + dy0 * dy0 + dz0 * dz0;
      const V4 d1 = dx1 * dx1 + dy1 * dy1 + dz1 * dz1;
      // second = std::min(second, std::max(best, d)), per lane.
      const V4 m0 = b0 < d0 ? d0 : b0, m1 = b1 < d1 ? d1 : b1;
      s0 = m0 < s0 ? m0 : s0;
      s1 = m1 < s1 ? m1 : s1;
      const auto lt0 = d0 < b0, lt1 = d1 < b1;
      b0 = lt0 ? d0 : b0;
      b1 = lt1 ? d1 : b1;
      i0 = lt0 ? fi : i0;
      i1 = lt1 ? fi : i1;
    }
    std::memcpy(best + k, &b0, sizeof b0);
    std::memcpy(best + k + 4, &b1, sizeof b1);
    std::memcpy(second + k, &s0, sizeof s0);
    std::memcpy(second + k + 4, &s1, sizeof s1);
    std::memcpy(index + k, &i0, sizeof i0);
    std::memcpy(index + k + 4, &i1, sizeof i1);
  }
  // As the generic path: a near tie when the second smallest value is within the bound.
  const double* __restrict dmax = ft.dmax.data();
  std::size_t near_ties = 0;
  for (std::size_t k = 0; k < len; ++k) {
    const double d = std::sqrt(best[k]);
    const double b = d + 1e-12 * (1.0 + d);
    const double bnd = b * b * (1.0 + 1e-12);
    const int f = static_cast<int>(index[k]);
    const int assigned = d < dmax[f] ? f : kNoFrame;
    const bool tie = second[k] <= bnd;
    frame[k] = tie ? kNearTie : assigned;
    near_ties += tie ? 1 : 0;
  }
  return near_ties;
}

/// The exact decision of one column, as the reference: largest relevance, lowest index on
/// equality, then the threshold.
int ExactColumn(const std::vector<ReferenceFrame>& frames, const SampleSet& s, std::size_t j) {
  const EuclideanDistance euclid;
  double best_r = -1.0;
  std::size_t chosen = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const double r = 1.0 / (1.0 + euclid(frames[i], s, j));
    if (r > best_r) {
      best_r = r;
      chosen = i;
    }
  }
  return euclid(frames[chosen], s, j) < frames[chosen].d_max_m ? static_cast<int>(chosen)
                                                               : kNoFrame;
}

SegmentationMatrix EuclideanSegmentationMatrix(const std::vector<ReferenceFrame>& frames,
                                               const SampleSet& samples) {
  const std::size_t m = frames.size();
  const std::size_t n = samples.size();
  SegmentationMatrix u;
  u.m = m;
  u.n = n;
  u.frame.resize(n);
  FrameTable ft;
  for (const auto& f : frames) {
    ft.ox.push_back(f.origin.x());
    ft.oy.push_back(f.origin.y());
    ft.oz.push_back(f.origin.z());
    ft.dmax.push_back(f.d_max_m);
  }
  std::size_t near_ties = 0;
  const std::size_t full = n - n % kTile;
  for (std::size_t start = 0; start < full; start += kChunk) {
    const std::size_t len = std::min(kChunk, full - start);
    near_ties += NearestFrameChunk(samples.x.data() + start, samples.y.data() + start,
                                   samples.z.data() + start, len, ft, u.frame.data() + start);
  }
  if (full < n) {
    // The last, partial tile: padded with copies of its first sample.
    double px[kTile], py[kTile], pz[kTile];
    int pf[kTile];
    for (std::size_t k = 0; k < kTile; ++k) {
      const std::size_t j = full + (full + k < n ? k : 0);
      px[k] = samples.x[j];
      py[k] = samples.y[j];
      pz[k] = samples.z[j];
    }
    NearestFrameChunk(px, py, pz, kTile, ft, pf);
    for (std::size_t j = full; j < n; ++j) {
      u.frame[j] = pf[j - full];
      near_ties += pf[j - full] == kNearTie ? 1 : 0;
    }
  }
  if (near_ties > 0) {
    for (std::size_t j = 0; j < n; ++j) {
      if (u.frame[j] == kNearTie) u.frame[j] = ExactColumn(frames, samples, j);
    }
  }
  return u;
}

}  // namespace

SegmentationMatrix ComputeSegmentationMatrix(const std::vector<ReferenceFrame>& frames,
                                             const SampleSet& samples,
                                             const DistanceFunction& distance) {
  if (frames.empty())
    throw std::invalid_argument("segmentation needs at least one reference frame");
  if (dynamic_cast<const EuclideanDistance*>(&distance) != nullptr)
    return EuclideanSegmentationMatrix(frames, samples);
  return GenericSegmentationMatrix(frames, samples, distance);
}

namespace {

/// One past the last index of the run of values equal to a[begin]. Whole equal blocks are
/// skipped with a vectorized test: demonstrations have long runs.
std::size_t RunEnd(const int* __restrict a, std::size_t begin, std::size_t n) {
  const int v = a[begin];
  std::size_t j = begin + 1;
  constexpr std::size_t kStride = 16;
  while (j + kStride <= n) {
    int diff = 0;
    for (std::size_t k = 0; k < kStride; ++k) diff |= a[j + k] ^ v;
    if (diff != 0) break;
    j += kStride;
  }
  while (j < n && a[j] == v) ++j;
  return j;
}

/// As RunEnd for pairs (pre[j], sub[j]).
std::size_t RunEnd(const int* __restrict pre, const int* __restrict sub, std::size_t begin,
                   std::size_t n) {
  const int p = pre[begin], s = sub[begin];
  std::size_t j = begin + 1;
  constexpr std::size_t kStride = 16;
  while (j + kStride <= n) {
    int diff = 0;
    for (std::size_t k = 0; k < kStride; ++k) diff |= (pre[j + k] ^ p) | (sub[j + k] ^ s);
    if (diff != 0) break;
    j += kStride;
  }
  while (j < n && pre[j] == p && sub[j] == s) ++j;
  return j;
}

/// A maximal run of equal columns of U.
struct FrameRun {
  std::size_t begin = 0, end = 0;
  int frame = kNoFrame;
};

/// W from the runs of U, run by run (equal columns of U give equal columns of W), and, when
/// `segments` is given, the segments: the runs of equal W columns, merged.
WeightMatrix WeightsFromRuns(const SegmentationMatrix& u, std::vector<Segment>* segments) {
  std::vector<FrameRun> runs;
  for (std::size_t begin = 0; begin < u.n;) {
    const std::size_t end = RunEnd(u.frame.data(), begin, u.n);
    runs.push_back({begin, end, u.frame[begin]});
    begin = end;
  }
  // Nearest assigned frame at or after each run.
  std::vector<int> next(runs.size());
  int nxt = kNoFrame;
  for (std::size_t r = runs.size(); r-- > 0;) {
    if (runs[r].frame != kNoFrame) nxt = runs[r].frame;
    next[r] = nxt;
  }
  if (nxt == kNoFrame) {
    throw std::invalid_argument(
        "no demonstration sample lies inside the hull of any reference frame (all columns of U "
        "are zero); check the hull radii");
  }
  WeightMatrix w;
  w.m = u.m;
  w.n = u.n;
  w.preceding.reserve(u.n);
  w.subsequent.reserve(u.n);
  int prev = kNoFrame;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    // An assigned run: its frame twice. Before the first assigned column: that column's frame.
    // After the last one (detach): the last referenced frame. Otherwise a transfer,
    // 0.5 u_p + 0.5 u_s (one frame with weight 1 if u_p == u_s).
    if (runs[r].frame != kNoFrame) prev = runs[r].frame;
    const int p = prev != kNoFrame ? prev : next[r];
    const int s = next[r] != kNoFrame ? next[r] : prev;
    const std::size_t len = runs[r].end - runs[r].begin;
    w.preceding.insert(w.preceding.end(), len, p);
    w.subsequent.insert(w.subsequent.end(), len, s);
    if (segments == nullptr) continue;
    if (!segments->empty() && segments->back().frame == p && segments->back().to_frame == s) {
      segments->back().end = runs[r].end;
      continue;
    }
    Segment seg;
    seg.kind = p == s ? Segment::Kind::kObject : Segment::Kind::kTransfer;
    seg.begin = runs[r].begin;
    seg.end = runs[r].end;
    seg.frame = p;
    seg.to_frame = s;
    segments->push_back(seg);
  }
  return w;
}

}  // namespace

WeightMatrix ComputeWeightMatrix(const SegmentationMatrix& u) {
  return WeightsFromRuns(u, nullptr);
}

std::vector<Segment> ExtractSegments(const WeightMatrix& w) {
  std::vector<Segment> out;
  const int* pre = w.preceding.data();
  const int* sub = w.subsequent.data();
  for (std::size_t begin = 0; begin < w.n;) {
    Segment seg;
    seg.frame = pre[begin];
    seg.to_frame = sub[begin];
    seg.kind = seg.frame == seg.to_frame ? Segment::Kind::kObject : Segment::Kind::kTransfer;
    seg.begin = begin;
    seg.end = RunEnd(pre, sub, begin, w.n);
    out.push_back(seg);
    begin = seg.end;
  }
  return out;
}

Segmentation SegmentDemonstration(const std::vector<ReferenceFrame>& frames,
                                  const SampleSet& samples, const DistanceFunction& distance) {
  Segmentation s;
  s.u = ComputeSegmentationMatrix(frames, samples, distance);
  s.w = WeightsFromRuns(s.u, &s.segments);  // W and its segments from the runs of U at once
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
