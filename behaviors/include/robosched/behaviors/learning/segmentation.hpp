#pragma once
/// @file segmentation.hpp
/// Segmentation of a demonstration into frames (Sec. 3.1 as read by PAPER-NOTES.md):
/// relevance R, segmentation matrix U, weight matrix W and the resulting segments.

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "robosched/behaviors/trajectory.hpp"

namespace robosched::learning {

/// A reference frame f_i as the segmentation sees it: an origin (metres, world), the radius
/// d_i,max of its hull (metres) and an optional reference time (seconds, temporal distances).
struct ReferenceFrame {
  std::string ref;  ///< Name: the object id, or "arm" for the initial-TCP frame.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double d_max_m = 0.0;
  double time_s = 0.0;
};

/// Demonstration samples in structure-of-arrays form (times in s, positions in m).
struct SampleSet {
  std::vector<double> t, x, y, z;
  std::size_t size() const { return t.size(); }
  static SampleSet From(const Trajectory& trajectory);
};

/// dist(f_i, t_j) >= 0 (pluggable). Implementations must make Row() return exactly the values
/// of operator() (same operations in the same order): the optimized segmentation uses Row(), the
/// scalar reference operator(), and both must agree bit for bit.
class DistanceFunction {
 public:
  virtual ~DistanceFunction() = default;
  /// Distance of sample j of `s` to frame `f`.
  virtual double operator()(const ReferenceFrame& f, const SampleSet& s, std::size_t j) const = 0;
  /// out[j - begin] = (*this)(f, s, j) for j in [begin, end). The default loops operator().
  virtual void Row(const ReferenceFrame& f, const SampleSet& s, std::size_t begin, std::size_t end,
                   double* out) const;
  /// Optional fast path: when the distance is the square root of a cheaper quantity, fill
  /// out[j - begin] with it so that (*this)(f, s, j) == std::sqrt(out[j - begin]) exactly, and
  /// return true. The segmentation then takes square roots only where it needs distances.
  virtual bool SquaredRow(const ReferenceFrame& f, const SampleSet& s, std::size_t begin,
                          std::size_t end, double* out) const;
};

/// Euclidean distance between the sample position and the frame origin, metres (the default).
class EuclideanDistance final : public DistanceFunction {
 public:
  double operator()(const ReferenceFrame& f, const SampleSet& s, std::size_t j) const override;
  void Row(const ReferenceFrame& f, const SampleSet& s, std::size_t begin, std::size_t end,
           double* out) const override;
  bool SquaredRow(const ReferenceFrame& f, const SampleSet& s, std::size_t begin, std::size_t end,
                  double* out) const override;
};

/// Spatio-temporal distance: Euclidean distance plus weight * |t_j - f.time_s| (weight in m/s).
/// With frame times set by SetClosestApproachTimes a frame only attracts samples near the time
/// the demonstrator actually visited it (e.g. when the path later passes its hull again).
class TemporalDistance final : public DistanceFunction {
 public:
  explicit TemporalDistance(double weight_m_per_s = 0.05) : weight_(weight_m_per_s) {}
  double operator()(const ReferenceFrame& f, const SampleSet& s, std::size_t j) const override;
  void Row(const ReferenceFrame& f, const SampleSet& s, std::size_t begin, std::size_t end,
           double* out) const override;

 private:
  double weight_;
};

/// Sets each frame's time_s to the time of the sample closest (Euclidean) to its origin.
void SetClosestApproachTimes(std::vector<ReferenceFrame>& frames, const SampleSet& samples);

/// R: m x n, r_ij = 1 / (1 + dist(f_i, t_j)). Dense, row-major.
struct RelevanceMatrix {
  std::size_t m = 0, n = 0;
  std::vector<double> r;
  double operator()(std::size_t i, std::size_t j) const { return r[i * n + j]; }
};

inline constexpr int kNoFrame = -1;

/// U: m x n with at most one 1 per column, stored as the assigned frame of each column.
/// u_ij = 1 iff frame i has the highest relevance for sample j (ties: lowest index) and
/// dist(f_i, t_j) < d_i,max; columns without an assigned frame hold kNoFrame.
struct SegmentationMatrix {
  std::size_t m = 0, n = 0;
  std::vector<int> frame;  ///< frame[j]: assigned frame of sample j, or kNoFrame.
  double operator()(std::size_t i, std::size_t j) const {
    return frame[j] == static_cast<int>(i) ? 1.0 : 0.0;
  }
};

/// W: m x n. Column j is u_j where assigned; else 0.5 u_p + 0.5 u_s (nearest assigned columns
/// before and after); with no assigned column after, u_p (detach); with none before, u_s.
/// Stored as two frames per column (equal when the column has a single weight 1).
struct WeightMatrix {
  std::size_t m = 0, n = 0;
  std::vector<int> preceding;   ///< First frame of column j (weight 1 if equal to subsequent).
  std::vector<int> subsequent;  ///< Second frame of column j.
  double operator()(std::size_t i, std::size_t j) const;
};

/// A maximal run of samples with the same column of W.
struct Segment {
  enum class Kind { kObject, kTransfer };
  Kind kind = Kind::kObject;
  std::size_t begin = 0;  ///< First sample.
  std::size_t end = 0;    ///< One past the last sample.
  int frame = 0;          ///< kObject: its frame; kTransfer: the preceding frame.
  int to_frame = 0;       ///< kTransfer: the subsequent frame (== frame for kObject).
  std::size_t size() const { return end - begin; }
  bool operator==(const Segment&) const = default;
};

/// The whole result of a segmentation.
struct Segmentation {
  SegmentationMatrix u;
  WeightMatrix w;
  std::vector<Segment> segments;
};

/// U by the optimized pipeline (blocked, vectorizable, exact: equals the reference).
SegmentationMatrix ComputeSegmentationMatrix(const std::vector<ReferenceFrame>& frames,
                                             const SampleSet& samples,
                                             const DistanceFunction& distance);
/// W from U. Throws std::invalid_argument when no sample is assigned to any frame.
WeightMatrix ComputeWeightMatrix(const SegmentationMatrix& u);
/// The segments: maximal runs of equal W columns, in time order.
std::vector<Segment> ExtractSegments(const WeightMatrix& w);
/// U, W and the segments with the Euclidean distance by default.
Segmentation SegmentDemonstration(const std::vector<ReferenceFrame>& frames,
                                  const SampleSet& samples);
Segmentation SegmentDemonstration(const std::vector<ReferenceFrame>& frames,
                                  const SampleSet& samples, const DistanceFunction& distance);

/// The plain scalar reference implementation, formula by formula, with dense matrices. Kept for
/// tests (the optimized pipeline must equal it exactly) and as executable documentation.
namespace reference {
struct DenseMatrix {
  std::size_t m = 0, n = 0;
  std::vector<double> v;
  double operator()(std::size_t i, std::size_t j) const { return v[i * n + j]; }
};
RelevanceMatrix Relevance(const std::vector<ReferenceFrame>& frames, const SampleSet& samples,
                          const DistanceFunction& distance);
DenseMatrix Segmentation(const std::vector<ReferenceFrame>& frames, const SampleSet& samples,
                         const DistanceFunction& distance);
DenseMatrix Weights(const DenseMatrix& u);
std::vector<Segment> Segments(const DenseMatrix& w);
}  // namespace reference

}  // namespace robosched::learning
