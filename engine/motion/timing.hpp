// Score time: bars and counts to seconds (seed paper §2.1: pulse, tempo by number, set
// instruction or Latin term), stretched to a recording where the score has `music` markers
// (engine/score/bmn-text.md §3.1).
//
// Contract: a count is one beat; bar N (1-based) starts after (N-1) full bars, whatever bar
// numbers were skipped, so bar N count C is beat b = (N-1) * counts_per_bar + (C-1). Score time
// 0 is beat 0 (bar 1 count 1), which is `music_offset` seconds into the recording: recording
// time = score time + music_offset. Without markers, time(b) = b * 60 / bpm. With markers, each
// marker (beat b_i, recording time t_i) is a point (b_i, t_i - music_offset) after (0, 0);
// between two points time is linear in the beat, and past the last point it continues at the
// last segment's rate (the recording's tempo as marked). Everything is for a playback tempo
// factor of 1 (time scales by 1/factor). time_of() is strictly increasing; beat_at() is its
// inverse.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "engine/score/ast.hpp"

namespace engine::motion {

// Beats per minute chosen for each tempo word (documented in engine/score/bmn-text.md).
double bpm_of(score::TempoWord w);
double bpm_of(const score::Tempo& t);

struct Timing {
  double bpm = 90.0;  // the notated tempo
  std::uint32_t counts_per_bar = 4;
  double music_offset = 0.0;  // seconds of the recording at score time 0
  // (beat, score seconds) of the markers, strictly increasing in both; (0, 0) is implied first
  std::vector<std::pair<double, double>> points;

  double seconds_per_count() const { return 60.0 / bpm; }  // the notated tempo's
  double beat_of(std::uint32_t bar, double count) const {
    return (static_cast<double>(bar) - 1.0) * counts_per_bar + (count - 1.0);
  }
  double time_of_beat(double beat) const;
  double time_of(std::uint32_t bar, double count) const { return time_of_beat(beat_of(bar, count)); }
  double beat_at(double seconds) const;  // inverse of time_of_beat
  // The local tempo at a beat, beats per minute (the segment's rate between markers).
  double bpm_at(double beat) const;
  // The bar and count at a time (inverse of time_of), for display and seeks.
  void bar_count_at(double seconds, std::uint32_t& bar, double& count) const;
};

Timing timing_of(const score::Score& s);

}  // namespace engine::motion
