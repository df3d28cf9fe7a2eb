// Score time: bars and counts to seconds (seed paper §2.1: pulse, tempo by number, set
// instruction or Latin term).
//
// Contract: a count is one beat; bar N (1-based) starts after (N-1) full bars, whatever bar
// numbers were skipped. time(bar, count) = ((bar-1) * counts_per_bar + (count-1)) * 60 / bpm,
// in seconds, for a playback tempo factor of 1 (time scales by 1/factor).
#pragma once

#include <cstdint>

#include "engine/score/ast.hpp"

namespace engine::motion {

// Beats per minute chosen for each tempo word (documented in engine/score/bmn-text.md).
double bpm_of(score::TempoWord w);
double bpm_of(const score::Tempo& t);

struct Timing {
  double bpm = 90.0;
  std::uint32_t counts_per_bar = 4;
  double seconds_per_count() const { return 60.0 / bpm; }
  double time_of(std::uint32_t bar, double count) const {
    return ((static_cast<double>(bar) - 1.0) * counts_per_bar + (count - 1.0)) *
           seconds_per_count();
  }
  // The bar and count at a time (inverse of time_of), for display and seeks.
  void bar_count_at(double seconds, std::uint32_t& bar, double& count) const;
};

Timing timing_of(const score::Score& s);

}  // namespace engine::motion
