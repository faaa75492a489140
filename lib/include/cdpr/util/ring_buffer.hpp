// A fixed-capacity FIFO (ETL style): storage inside the object, no heap, O(1) push and pop.
// Single-threaded; the LCM bridge's cross-thread ring is a different, lock-free type.
#pragma once

namespace cdpr {

template <class T, int Capacity>
class RingBuffer {
  static_assert(Capacity > 0, "a ring buffer holds at least one element");

 public:
  static constexpr int capacity() { return Capacity; }
  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  bool full() const { return count_ == Capacity; }

  // False (and nothing stored) when full.
  bool push(const T& value) {
    if (count_ == Capacity) return false;
    items_[wrap(head_ + count_)] = value;
    ++count_;
    return true;
  }
  // False when empty.
  bool pop(T& out) {
    if (count_ == 0) return false;
    out = items_[head_];
    head_ = wrap(head_ + 1);
    --count_;
    return true;
  }
  // Moves up to `max` elements from the front into out[0..), in at most two contiguous runs;
  // returns how many.
  int pop_into(T* out, int max) {
    const int take = max < count_ ? (max > 0 ? max : 0) : count_;
    const int first = take < Capacity - head_ ? take : Capacity - head_;
    for (int k = 0; k < first; ++k) out[k] = items_[head_ + k];
    for (int k = first; k < take; ++k) out[k] = items_[k - first];
    head_ = wrap(head_ + take);
    count_ -= take;
    return take;
  }
  const T& front() const { return items_[head_]; }
  // The k-th element from the front (0 ≤ k < size()).
  const T& at(int k) const { return items_[wrap(head_ + k)]; }
  void clear() {
    head_ = 0;
    count_ = 0;
  }

 private:
  // i in [0, 2 Capacity): one compare instead of a signed division (the simulated bus moves every
  // frame through one of these per endpoint).
  static int wrap(int i) { return i >= Capacity ? i - Capacity : i; }
  T items_[Capacity] = {};
  int head_ = 0;
  int count_ = 0;
};

}  // namespace cdpr
