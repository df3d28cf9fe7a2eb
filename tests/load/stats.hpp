// Figures the load generator keeps while it streams: a fixed-size histogram of durations and the
// per-socket frame accounting. No allocation after construction, no locks: each load thread
// owns its own and they are merged at the end.
//
// Units: durations in microseconds (µs); rates in Hz (frames per second).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace load {

// Durations from 0 to kSpanUs at kBucketUs resolution; longer ones land in an overflow bucket
// (their exact maximum is still kept). Negative inputs count as 0.
class Histogram {
 public:
  static constexpr std::int64_t kBucketUs = 10;
  static constexpr std::int64_t kSpanUs = 2'000'000;  // 2 s

  Histogram();
  void add(std::int64_t us);
  void merge(const Histogram& other);
  std::uint64_t count() const { return count_; }
  // The smallest bucket upper bound (µs) at or below which a fraction p (0..1) of the samples
  // fall; the exact maximum for p = 1 or when the quantile is in the overflow bucket. 0 when
  // empty.
  std::int64_t quantile(double p) const;
  std::int64_t max() const { return max_; }
  double mean() const { return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0; }

 private:
  std::vector<std::uint32_t> buckets_;  // kSpanUs / kBucketUs + 1 (the last: overflow)
  std::uint64_t count_ = 0;
  std::int64_t sum_ = 0;
  std::int64_t max_ = 0;
};

// One socket's frames inside the measurement window. Frame indices increase by 1 per room tick
// (proto/README.md), so a gap is a frame this socket never got; arrival times of the first and
// last frame give the room's real tick rate without window-edge error.
struct SocketFrames {
  std::uint64_t received = 0;  // frames that arrived inside the window
  std::uint64_t gaps = 0;      // frames skipped between consecutive arrivals (index gaps)
  std::uint64_t bytes = 0;     // payload bytes of those frames
  std::uint32_t first_index = 0, last_index = 0;
  std::int64_t first_arrival_us = 0, last_arrival_us = 0;  // steady clock

  // Records one frame; returns the index gap to the previous one (0 for the first).
  std::uint64_t add(std::uint32_t index, std::int64_t arrival_us, std::size_t size);
  // The room's tick rate seen by this socket (index span over arrival span), Hz; 0 with fewer
  // than two frames.
  double rate_hz() const;
  // Frames the room produced inside the window (first to last index, both counted).
  std::uint64_t produced() const { return received ? std::uint64_t{last_index - first_index} + 1 : 0; }
};

}  // namespace load
