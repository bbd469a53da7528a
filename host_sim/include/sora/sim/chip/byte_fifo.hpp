// SPDX-License-Identifier: MIT
// sora::sim::chip — a chip FIFO's storage: a fixed-capacity byte ring that
// holds whole frames (a frame is one FIFO packet / word in the chip's own
// format). Heap-free; what happens when it is full is the chip's policy, so
// both "drop the new frame" and "overwrite the oldest" are offered.
#pragma once

#include <cstddef>
#include <cstdint>

namespace sora::sim::chip {

template <std::size_t CapacityBytes>
class ByteFifo {
 public:
  static constexpr std::size_t capacity = CapacityBytes;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::size_t room() const { return capacity - size_; }
  void clear() { head_ = size_ = 0; }

  /// Appends the frame if it fits whole; returns false (nothing stored)
  /// otherwise, or when n > capacity.
  bool push_if_room(const std::uint8_t* frame, std::size_t n) {
    if (n > room()) return false;
    for (std::size_t i = 0; i < n; ++i) buf_[(head_ + size_ + i) % capacity] = frame[i];
    size_ += n;
    return true;
  }
  /// Appends the frame, first dropping `frame_bytes`-sized frames from the
  /// front until it fits; returns how many frames were dropped. Precondition:
  /// the FIFO holds whole frames of frame_bytes and n <= capacity.
  std::size_t push_dropping_oldest(const std::uint8_t* frame, std::size_t n,
                                   std::size_t frame_bytes) {
    std::size_t dropped = 0;
    while (n > room() && size_ >= frame_bytes && frame_bytes > 0) {
      discard(frame_bytes);
      ++dropped;
    }
    if (!push_if_room(frame, n)) return dropped;
    return dropped;
  }
  /// Removes and returns the oldest byte; `fill` when empty.
  std::uint8_t pop(std::uint8_t fill = 0) {
    if (size_ == 0) return fill;
    const std::uint8_t b = buf_[head_];
    head_ = (head_ + 1) % capacity;
    --size_;
    return b;
  }
  /// Byte i from the front (i < size()), without removing it.
  std::uint8_t peek(std::size_t i) const { return buf_[(head_ + i) % capacity]; }
  void discard(std::size_t n) {
    if (n > size_) n = size_;
    head_ = (head_ + n) % capacity;
    size_ -= n;
  }

 private:
  std::uint8_t buf_[capacity] = {};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace sora::sim::chip
