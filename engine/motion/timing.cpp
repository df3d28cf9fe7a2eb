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

void Timing::bar_count_at(double seconds, std::uint32_t& bar, double& count) const {
  const double beats = std::max(0.0, seconds / seconds_per_count());
  const double b = std::floor(beats / counts_per_bar);
  bar = static_cast<std::uint32_t>(b) + 1;
  count = beats - b * counts_per_bar + 1.0;
}

Timing timing_of(const score::Score& s) {
  Timing t;
  t.bpm = bpm_of(s.header.tempo);
  t.counts_per_bar = s.header.meter.counts == 0 ? 4 : s.header.meter.counts;
  return t;
}

}  // namespace engine::motion
