#pragma once
/// @file head_queue.hpp
/// A double-ended queue in one vector and a head index: the coordinator's stamp-ordered ready
/// queue, which takes entries mostly at the back and drops them at the front. Unlike std::deque
/// it keeps its storage as it cycles (no block allocated and freed every few entries). Part of
/// the simulator engine (docs/architecture.md).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace robosched::engine {

/// The entries are data_[head_, data_.size()); the slots before head_ are free room (at the
/// front, for push_front, or left by pop_front and reclaimed by push_back once they are at least
/// as many as the entries). T: default-constructible, copyable. Copyable value.
template <class T>
class HeadQueue {
 public:
  using iterator = typename std::vector<T>::iterator;
  using const_iterator = typename std::vector<T>::const_iterator;

  bool empty() const { return head_ == data_.size(); }
  std::size_t size() const { return data_.size() - head_; }
  T& front() { return data_[head_]; }
  const T& front() const { return data_[head_]; }
  T& back() { return data_.back(); }
  const T& back() const { return data_.back(); }
  iterator begin() { return data_.begin() + static_cast<std::ptrdiff_t>(head_); }
  iterator end() { return data_.end(); }
  const_iterator begin() const { return data_.begin() + static_cast<std::ptrdiff_t>(head_); }
  const_iterator end() const { return data_.end(); }

  // (The usual paths inline; making or reclaiming room is out of line.)
  [[gnu::always_inline]] void push_back(const T& v) {
    if (head_ >= kMinReclaim && head_ > size()) Reclaim();  // mostly free room at the front
    data_.push_back(v);
  }
  [[gnu::always_inline]] void push_front(const T& v) {
    if (head_ == 0) MakeRoom();
    data_[--head_] = v;
  }
  [[gnu::always_inline]] void pop_front() {
    if (++head_ == data_.size()) {  // empty: all of the storage is room at the back again
      data_.clear();
      head_ = 0;
    }
  }
  /// Inserts `v` before `pos` (an iterator into the entries); returns where it is.
  iterator insert(const_iterator pos, const T& v) { return data_.insert(pos, v); }
  /// Erases the entries for which `pred` holds, keeping the order of the others.
  template <class Pred>
  void erase_if(Pred pred) {
    data_.erase(std::remove_if(begin(), end(), pred), data_.end());
    if (empty()) {
      data_.clear();
      head_ = 0;
    }
  }

 private:
  /// The room before the entries becomes room after them.
  [[gnu::noinline]] void Reclaim() {
    data_.erase(data_.begin(), begin());
    head_ = 0;
  }
  /// Room at the front, as much as there are entries (so push_front is amortised O(1)).
  [[gnu::noinline]] void MakeRoom() {
    const std::size_t room = std::max(size(), kMinRoom);
    data_.insert(data_.begin(), room, T{});
    head_ = room;
  }

  static constexpr std::size_t kMinRoom = 8;
  static constexpr std::size_t kMinReclaim = 32;
  std::vector<T> data_;
  std::size_t head_ = 0;
};

}  // namespace robosched::engine
