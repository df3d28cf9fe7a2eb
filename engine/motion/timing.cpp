#include "engine/motion/timing.hpp"

#include <algorithm>
#include <cmath>

namespace engine::motion {

double bpm_of(score::TempoWord w) {
  using T = score::TempoWord;
  switch (w) {
    // set instructions
    case T::slow: return 60;
    case T::moderate: return 90;
    case T::fast: return 132;
    // Latin terms: the middle of the usual metronome ranges
    case T::grave: return 40;
    case T::largo: return 50;
    case T::lento: return 56;
    case T::larghetto: return 63;
    case T::adagio: return 70;
    case T::andante: return 88;
    case T::andantino: return 96;
    case T::moderato: return 108;
    case T::allegretto: return 116;
    case T::allegro: return 132;
    case T::vivace: return 150;
    case T::presto: return 176;
    case T::prestissimo: return 200;
  }
  return 90;
}

double bpm_of(const score::Tempo& t) {
  if (t.bpm) return *t.bpm;
  if (t.word) return bpm_of(*t.word);
  return bpm_of(score::TempoWord::moderate);
}

namespace {

// The segment [a, b] of (beat, seconds) points that holds `x` of coordinate `key` (0: beat,
// 1: seconds); before the first point the first segment, past the last point the last one.
template <int key>
std::pair<std::pair<double, double>, std::pair<double, double>> segment(
    const std::vector<std::pair<double, double>>& pts, double x) {
  const std::pair<double, double> origin{0.0, 0.0};
  std::size_t i = 0;
  while (i < pts.size() && std::get<key>(pts[i]) < x) ++i;
  if (i == pts.size()) i = pts.size() - 1;  // past the end: the last segment continues
  return {i == 0 ? origin : pts[i - 1], pts[i]};
}

}  // namespace

double Timing::time_of_beat(double beat) const {
  if (points.empty()) return beat * seconds_per_count();
  const auto [a, b] = segment<0>(points, beat);
  return a.second + (beat - a.first) * (b.second - a.second) / (b.first - a.first);
}

double Timing::beat_at(double seconds) const {
  if (points.empty()) return seconds / seconds_per_count();
  const auto [a, b] = segment<1>(points, seconds);
  return a.first + (seconds - a.second) * (b.first - a.first) / (b.second - a.second);
}

double Timing::bpm_at(double beat) const {
  if (points.empty()) return bpm;
  const auto [a, b] = segment<0>(points, std::max(beat, 0.0) + 1e-9);
  return 60.0 * (b.first - a.first) / (b.second - a.second);
}

void Timing::bar_count_at(double seconds, std::uint32_t& bar, double& count) const {
  const double beats = std::max(0.0, beat_at(std::max(0.0, seconds)));
  const double b = std::floor(beats / counts_per_bar);
  bar = static_cast<std::uint32_t>(b) + 1;
  count = beats - b * counts_per_bar + 1.0;
}

Timing timing_of(const score::Score& s) {
  Timing t;
  t.bpm = bpm_of(s.header.tempo);
  t.counts_per_bar = s.header.meter.counts == 0 ? 4 : s.header.meter.counts;
  t.music_offset = s.header.music.offset;
  for (const auto& m : s.header.music.markers)
    t.points.emplace_back(t.beat_of(m.bar, m.count), m.time - t.music_offset);
  return t;
}

}  // namespace engine::motion
