#pragma once
/// @file event_queue.hpp
/// A pending-event set with a total order: (time, sequence number of scheduling).

#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

#include "robosched/sim/sim_time.hpp"

namespace robosched {

/// Min-heap of events ordered by (time, sequence). Two events at the same time come out in the
/// order they were scheduled, never in an order left to the heap. Not thread-safe.
template <typename Payload>
class EventQueue {
 public:
  struct Entry {
    SimTime time;
    std::uint64_t sequence = 0;
    Payload payload;
  };

  /// Schedules an event; returns its sequence number.
  std::uint64_t Push(SimTime time, Payload payload) {
    const std::uint64_t seq = next_sequence_++;
    heap_.push_back(Entry{time, seq, std::move(payload)});
    SiftUp(heap_.size() - 1);
    return seq;
  }
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  /// The earliest event. Precondition: not empty.
  const Entry& Top() const { return heap_.front(); }
  /// Removes and returns the earliest event. Precondition: not empty.
  Entry Pop() {
    if (heap_.empty()) std::abort();
    Entry out = std::move(heap_.front());
    heap_.front() = std::move(heap_.back());
    heap_.pop_back();
    if (!heap_.empty()) SiftDown(0);
    return out;
  }
  void Clear() { heap_.clear(); }
  void Reserve(std::size_t n) { heap_.reserve(n); }

 private:
  static bool Less(const Entry& a, const Entry& b) {
    return a.time < b.time || (a.time == b.time && a.sequence < b.sequence);
  }
  void SiftUp(std::size_t i) {
    Entry e = std::move(heap_[i]);
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!Less(e, heap_[parent])) break;
      heap_[i] = std::move(heap_[parent]);
      i = parent;
    }
    heap_[i] = std::move(e);
  }
  void SiftDown(std::size_t i) {
    const std::size_t n = heap_.size();
    Entry e = std::move(heap_[i]);
    for (;;) {
      std::size_t child = 2 * i + 1;
      if (child >= n) break;
      if (child + 1 < n && Less(heap_[child + 1], heap_[child])) ++child;
      if (!Less(heap_[child], e)) break;
      heap_[i] = std::move(heap_[child]);
      i = child;
    }
    heap_[i] = std::move(e);
  }

  std::vector<Entry> heap_;
  std::uint64_t next_sequence_ = 0;
};

}  // namespace robosched
