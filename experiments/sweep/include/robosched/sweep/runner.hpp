#pragma once
/// @file runner.hpp
/// Runs the points of a sweep on a pool of worker threads (and across MPI ranks) and hands
/// their rows to a sink in point order, whatever the number of threads or ranks. Memory stays
/// bounded: workers run at most a fixed window of points ahead of the writer.

#include <cstdint>
#include <string>
#include <vector>

#include "robosched/sweep/results.hpp"
#include "robosched/sweep/sweep.hpp"

namespace robosched::sweep {

/// The points a run covers: indices in [from, to) with index % shard_count == shard_index.
struct Selection {
  std::uint64_t from = 0;
  std::uint64_t to = 0;  ///< Exclusive.
  std::uint64_t shard_index = 0;
  std::uint64_t shard_count = 1;
  /// Number of selected points.
  std::uint64_t Count() const;
  bool Contains(std::uint64_t p) const;
};

/// MPI, initialised only when the process was started by an MPI launcher (mpirun sets
/// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK); otherwise one process, no MPI calls at all.
/// Non-copyable; finalizes MPI when destroyed.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool active() const { return active_; }
  /// Rank 0 tells every rank whether to start (`ok`) and the points already done; returns the
  /// shared `ok` (other ranks get rank 0's value and `done`).
  bool ShareStart(bool ok, std::vector<std::uint64_t>* done) const;
  /// Ends every rank at once (after an error on one of them).
  [[noreturn]] void Abort(int code) const;

 private:
  int rank_ = 0;
  int size_ = 1;
  bool active_ = false;
};

/// How to run.
struct RunOptions {
  int jobs = 1;                     ///< Worker threads per process.
  Selection selection;              ///< The points.
  std::vector<std::uint64_t> done;  ///< Points already in the results (sorted): skipped.
  bool progress = true;             ///< Progress on stderr (rank 0).
  double commit_interval_s = 0.5;   ///< Commit a batch at least this often...
  std::size_t commit_rows = 8192;   ///< ...or after this many rows.
  std::string label = "sweep";      ///< For progress lines.
};

/// What a run did.
struct RunStats {
  std::uint64_t points = 0;  ///< Rows written (rank 0) or computed (other ranks).
  double seconds = 0.0;
};

/// Number of selected points that are not in `done`.
std::uint64_t RemainingPoints(const Selection& selection, const std::vector<std::uint64_t>& done);

/// Runs the remaining points of `selection`. Rank 0 writes every row to `sink` in point order
/// (committing in batches); other ranks send theirs to rank 0 (their `sink` is unused). Points
/// are dealt to ranks round robin in point order. Exceptions of workers are rethrown.
RunStats RunSweep(const Sweep& sweep, const RunOptions& options, ResultSink* sink,
                  const MpiSession& mpi);

}  // namespace robosched::sweep
