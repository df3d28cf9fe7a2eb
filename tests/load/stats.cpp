#include "tests/load/stats.hpp"

#include <algorithm>

namespace load {

Histogram::Histogram() : buckets_(kSpanUs / kBucketUs + 1, 0) {}

void Histogram::add(std::int64_t us) {
  us = std::max<std::int64_t>(us, 0);
  const std::size_t b = std::min<std::size_t>(static_cast<std::size_t>(us / kBucketUs),
                                              buckets_.size() - 1);
  ++buckets_[b];
  ++count_;
  sum_ += us;
  max_ = std::max(max_, us);
}

void Histogram::merge(const Histogram& o) {
  for (std::size_t i = 0; i < buckets_.size(); ++i) buckets_[i] += o.buckets_[i];
  count_ += o.count_;
  sum_ += o.sum_;
  max_ = std::max(max_, o.max_);
}

std::int64_t Histogram::quantile(double p) const {
  if (count_ == 0) return 0;
  if (p >= 1.0) return max_;
  const auto rank = static_cast<std::uint64_t>(std::max(0.0, p) * static_cast<double>(count_));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i + 1 < buckets_.size(); ++i) {
    seen += buckets_[i];
    if (seen > rank) return std::min(max_, static_cast<std::int64_t>(i + 1) * kBucketUs);
  }
  return max_;
}

std::uint64_t SocketFrames::add(std::uint32_t index, std::int64_t arrival_us, std::size_t size) {
  std::uint64_t gap = 0;
  if (received == 0) {
    first_index = index;
    first_arrival_us = arrival_us;
  } else {
    const std::uint32_t step = index - last_index;  // wraps at 2^32 like the index
    gap = step > 0 ? step - 1 : 0;
    gaps += gap;
  }
  last_index = index;
  last_arrival_us = arrival_us;
  ++received;
  bytes += size;
  return gap;
}

double SocketFrames::rate_hz() const {
  if (received < 2 || last_arrival_us <= first_arrival_us) return 0.0;
  return static_cast<double>(last_index - first_index) /
         (static_cast<double>(last_arrival_us - first_arrival_us) * 1e-6);
}

}  // namespace load
