#include "robosched/sweep/runner.hpp"

#include <fmt/format.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "robosched/sweep/progress.hpp"

namespace robosched::sweep {

std::uint64_t Selection::Count() const {
  if (from >= to || shard_count == 0) return 0;
  const std::uint64_t first = from + (shard_index + shard_count - from % shard_count) % shard_count;
  if (first >= to) return 0;
  return (to - 1 - first) / shard_count + 1;
}

bool Selection::Contains(std::uint64_t p) const {
  return p >= from && p < to && p % shard_count == shard_index;
}

std::uint64_t RemainingPoints(const Selection& selection, const std::vector<std::uint64_t>& done) {
  std::uint64_t n = selection.Count();
  for (std::uint64_t p : done) n -= selection.Contains(p) ? 1 : 0;
  return n;
}

// ---- MPI -------------------------------------------------------------------------------------

MpiSession::MpiSession() {
  const bool launched =
      std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
  if (!launched) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (active_) MPI_Finalize();
}

bool MpiSession::ShareStart(bool ok, std::vector<std::uint64_t>* done) const {
  if (!active_ || size_ == 1) return ok;
  unsigned long long head[2] = {ok ? 1ULL : 0ULL, done->size()};
  MPI_Bcast(head, 2, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  done->resize(head[1]);
  if (head[1] > 0) {
    static_assert(sizeof(unsigned long long) == sizeof(std::uint64_t));
    MPI_Bcast(done->data(), static_cast<int>(head[1]), MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  }
  return head[0] == 1;
}

void MpiSession::Abort(int code) const {
  if (active_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

namespace {

constexpr int kRowsTag = 17;

/// Params + Build + Simulate, the row appended to `row`.
void RunPoint(const Sweep& sweep, std::uint64_t index, Episode& ep, std::string& row) {
  const PointParams p = sweep.Params(index);
  sweep.Build(p, ep);
  SimOptions opt;
  opt.motion = ep.motion.get();
  Sweep::AppendRow(p, Simulate(ep.scenario, *ep.policy, opt), row);
}

/// Commits a sink's batch every `commit_rows` rows and at least every `commit_interval_s`.
class BatchClock {
 public:
  BatchClock(const RunOptions& o, ResultSink* sink) : o_(o), sink_(sink) {}
  void Added(double t) {
    if (++rows_ >= o_.commit_rows || t - last_ >= o_.commit_interval_s) {
      sink_->Commit();
      rows_ = 0;
      last_ = t;
    }
  }

 private:
  const RunOptions& o_;
  ResultSink* sink_;
  std::size_t rows_ = 0;
  double last_ = 0.0;
};

/// The remaining points of a selection, in order, optionally only every `stride`-th of them
/// starting at the `offset`-th (an MPI rank's share).
class PointCursor {
 public:
  PointCursor(const Selection& s, const std::vector<std::uint64_t>& done, std::uint64_t stride,
              std::uint64_t offset)
      : s_(s), done_(done), stride_(stride), offset_(offset) {
    next_ = s.from + (s.shard_index + s.shard_count - s.from % s.shard_count) % s.shard_count;
  }
  /// The next point of this share; false at the end.
  bool Next(std::uint64_t* out) {
    while (next_ < s_.to) {
      const std::uint64_t p = next_;
      next_ += s_.shard_count;
      while (d_ < done_.size() && done_[d_] < p) ++d_;
      if (d_ < done_.size() && done_[d_] == p) continue;
      const std::uint64_t ordinal = ordinal_++;
      if (ordinal % stride_ != offset_) continue;
      *out = p;
      return true;
    }
    return false;
  }
  /// Ordinal, among the remaining points, of the point returned last (stride 1: its owner
  /// rank is ordinal % ranks).
  std::uint64_t last_ordinal() const { return ordinal_ - 1; }

 private:
  Selection s_;
  const std::vector<std::uint64_t>& done_;
  std::uint64_t stride_, offset_;
  std::uint64_t next_ = 0;
  std::size_t d_ = 0;
  std::uint64_t ordinal_ = 0;
};

/// Worker threads that run the points of a cursor and give their rows back in order.
class OrderedPool {
 public:
  OrderedPool(const Sweep& sweep, PointCursor cursor, int jobs)
      : sweep_(sweep),
        cursor_(std::move(cursor)),
        window_(std::max<std::size_t>(1024, 128 * static_cast<std::size_t>(jobs))),
        slots_(window_) {
    for (int j = 0; j < jobs; ++j) threads_.emplace_back([this] { Work(); });
  }
  ~OrderedPool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    space_.notify_all();
    for (auto& t : threads_) t.join();
  }
  OrderedPool(const OrderedPool&) = delete;
  OrderedPool& operator=(const OrderedPool&) = delete;

  /// The next row in point order; false when every point is done.
  bool Next(std::string* row) {
    std::unique_lock<std::mutex> lock(m_);
    Slot& s = slots_[consumed_ % window_];
    ready_.wait(lock, [&] { return error_ || s.ready || (exhausted_ && consumed_ == claimed_); });
    if (error_) std::rethrow_exception(error_);
    if (!s.ready) return false;
    row->swap(s.row);
    s.ready = false;
    ++consumed_;
    if (waiting_ > 0) space_.notify_all();
    return true;
  }

 private:
  static constexpr std::size_t kChunk = 8;
  struct Slot {
    bool ready = false;
    std::string row;
  };

  void Work() {
    Episode ep;
    std::uint64_t points[kChunk];
    std::string rows[kChunk];
    std::unique_lock<std::mutex> lock(m_);
    while (true) {
      ++waiting_;
      space_.wait(lock,
                  [&] { return stop_ || exhausted_ || claimed_ + kChunk <= consumed_ + window_; });
      --waiting_;
      if (stop_ || exhausted_) return;
      const std::uint64_t first = claimed_;
      std::size_t n = 0;
      while (n < kChunk && cursor_.Next(&points[n])) ++n;
      claimed_ += n;
      if (n < kChunk) exhausted_ = true;
      lock.unlock();
      try {
        for (std::size_t k = 0; k < n; ++k) {
          rows[k].clear();
          RunPoint(sweep_, points[k], ep, rows[k]);
        }
      } catch (...) {
        lock.lock();
        if (!error_) error_ = std::current_exception();
        ready_.notify_all();
        return;
      }
      lock.lock();
      for (std::size_t k = 0; k < n; ++k) {
        Slot& s = slots_[(first + k) % window_];
        s.row.swap(rows[k]);
        s.ready = true;
      }
      ready_.notify_all();
      if (exhausted_) space_.notify_all();
    }
  }

  const Sweep& sweep_;
  PointCursor cursor_;
  const std::size_t window_;
  std::vector<Slot> slots_;
  std::vector<std::thread> threads_;
  std::mutex m_;
  std::condition_variable ready_, space_;
  std::uint64_t claimed_ = 0, consumed_ = 0;
  int waiting_ = 0;
  bool exhausted_ = false, stop_ = false;
  std::exception_ptr error_;
};

/// Waits for an MPI request, sleeping between polls instead of spinning.
void WaitFor(MPI_Request& req) {
  int done = 0;
  while (true) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
}

/// Rows received from one MPI rank, in its order.
struct RemoteRows {
  std::string buf;
  std::size_t pos = 0;
  bool Take(std::string* row) {
    if (pos >= buf.size()) return false;
    const std::size_t nl = buf.find('\n', pos);
    row->assign(buf, pos, nl - pos + 1);
    pos = nl + 1;
    return true;
  }
};

}  // namespace

RunStats RunSweep(const Sweep& sweep, const RunOptions& options, ResultSink* sink,
                  const MpiSession& mpi) {
  const auto ranks = static_cast<std::uint64_t>(mpi.size());
  const auto rank = static_cast<std::uint64_t>(mpi.rank());
  const int jobs = std::max(1, options.jobs);
  const bool inline_run = jobs == 1 && ranks == 1;
  std::unique_ptr<OrderedPool> pool;
  if (!inline_run) {
    pool = std::make_unique<OrderedPool>(
        sweep, PointCursor(options.selection, options.done, ranks, rank), jobs);
  }
  RunStats stats;
  std::string row;
  if (rank != 0) {
    // Send this rank's rows to rank 0 in batches.
    std::string batch;
    Progress clock(false, 0, "");
    auto send = [&] {
      if (batch.empty()) return;
      // Non-blocking send, polled with short sleeps: MPI's blocking calls spin on a core
      // that the worker threads need.
      MPI_Request req;
      MPI_Isend(batch.data(), static_cast<int>(batch.size()), MPI_CHAR, 0, kRowsTag, MPI_COMM_WORLD,
                &req);
      WaitFor(req);
      batch.clear();
    };
    while (pool->Next(&row)) {
      batch += row;
      ++stats.points;
      if (batch.size() > (1u << 20) || stats.points % 512 == 0) send();
    }
    send();
    stats.seconds = clock.Elapsed();
    return stats;
  }
  const std::uint64_t total = RemainingPoints(options.selection, options.done);
  Progress progress(options.progress, total, options.label);
  PointCursor all(options.selection, options.done, 1, 0);
  BatchClock batch(options, sink);
  std::uint64_t p = 0;
  std::vector<RemoteRows> remote(ranks);
  Episode ep;
  while (all.Next(&p)) {
    const std::uint64_t owner = all.last_ordinal() % ranks;
    bool got = false;
    if (inline_run) {
      // One worker and no other rank: the point runs on this thread (no hand-over of rows
      // between threads).
      row.clear();
      RunPoint(sweep, p, ep, row);
      got = true;
    } else if (owner == 0) {
      got = pool->Next(&row);
    } else {
      RemoteRows& r = remote[owner];
      if (!r.Take(&row)) {
        MPI_Status st;
        int arrived = 0;
        while (true) {
          MPI_Iprobe(static_cast<int>(owner), kRowsTag, MPI_COMM_WORLD, &arrived, &st);
          if (arrived) break;
          std::this_thread::sleep_for(std::chrono::microseconds(100));
        }
        int count = 0;
        MPI_Get_count(&st, MPI_CHAR, &count);
        r.buf.resize(static_cast<std::size_t>(count));
        r.pos = 0;
        MPI_Recv(r.buf.data(), count, MPI_CHAR, static_cast<int>(owner), kRowsTag, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        got = r.Take(&row);
      } else {
        got = true;
      }
    }
    if (!got) throw std::logic_error(fmt::format("sweep: no row for point {}", p));
    sink->Add(row);
    ++stats.points;
    batch.Added(progress.Elapsed());
    progress.Update(stats.points);
  }
  sink->Commit();
  stats.seconds = progress.Elapsed();
  progress.Finish(stats.points);
  return stats;
}

}  // namespace robosched::sweep
