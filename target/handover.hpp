#pragma once
// The lock-free hand-over between the two cores: a triple buffer holding the
// latest value one producer wrote for one consumer. Both sides are
// wait-free (one atomic exchange, no loop, no lock), so neither task can be
// delayed by the other: the producer never waits for the consumer to read,
// and the consumer always gets the newest complete value, never a torn one.
// A value is written into back(), then publish() swaps it with the middle
// slot; take() swaps the middle slot with the consumer's front slot when it
// holds something new. Flight rules: no heap, no exceptions, fixed size.
#include <atomic>
#include <cstdint>

namespace jezero::target {

template <class T>
class Handover {
 public:
  // Producer side (one task only). The slot the next value is written into.
  T& back() { return slots_[producer_.back]; }
  // Makes back() the newest value; back() is then another, free slot.
  void publish() {
    const std::uint32_t prev = middle_.exchange(producer_.back | kFresh, std::memory_order_acq_rel);
    producer_.back = prev & kIndex;
  }

  // Consumer side (one task only). True when a value newer than the last
  // taken one was published; front() then holds it (and keeps it until the
  // next successful take).
  bool take() {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    const std::uint32_t prev = middle_.exchange(consumer_.front, std::memory_order_acq_rel);
    consumer_.front = prev & kIndex;
    return true;
  }
  const T& front() const { return slots_[consumer_.front]; }

 private:
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free,
                "the hand-over needs a lock-free 32-bit atomic");
  static constexpr std::uint32_t kIndex = 3;  // slot index bits
  static constexpr std::uint32_t kFresh = 4;  // set by publish, cleared by take
  // Each side's index on its own cache line: no false sharing between cores.
  struct alignas(64) Producer {
    std::uint32_t back = 0;
  };
  struct alignas(64) Consumer {
    std::uint32_t front = 2;
  };
  alignas(64) T slots_[3]{};
  alignas(64) std::atomic<std::uint32_t> middle_{1};
  Producer producer_;
  Consumer consumer_;
};

}  // namespace jezero::target
