// Single-producer single-consumer lock-free ring of fixed capacity (no allocation after construction).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>

namespace juggler::controller {

//! Lock-free SPSC queue of N - 1 elements: one thread push()es, one other thread pop()s.
template <class T, std::size_t N>
class SpscQueue {
 public:
  //! Producer side; false when full.
  bool push(const T& v) {
    const std::size_t h = head_.load(std::memory_order_relaxed), next = (h + 1) % N;
    if (next == tail_.load(std::memory_order_acquire)) return false;
    buf_[h] = v;
    head_.store(next, std::memory_order_release);
    return true;
  }
  //! Consumer side; false when empty.
  bool pop(T& out) {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = buf_[t];
    tail_.store((t + 1) % N, std::memory_order_release);
    return true;
  }

 private:
  std::array<T, N> buf_{};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace juggler::controller
