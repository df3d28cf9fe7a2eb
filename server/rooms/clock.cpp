#include "server/rooms/clock.hpp"

#include <algorithm>
#include <cmath>

namespace server::rooms {

double Timeline::bar_start(int bar) const { return bars[static_cast<std::size_t>(bar - 1)].start; }
double Timeline::bar_end(int bar) const {
  const auto& b = bars[static_cast<std::size_t>(bar - 1)];
  return b.start + b.duration;
}

Clock::Clock(Timeline t, std::uint64_t now_us) : timeline_(std::move(t)) {
  state_.at_us = now_us;
  for (const auto& d : timeline_.dancers) state_.dancers.push_back(d.id);
}

Clock::Clock(Timeline t, proto::RoomState state)
    : timeline_(std::move(t)), state_(std::move(state)) {}

bool Clock::adopt(const proto::RoomState& state, std::uint64_t now_us, bool& jumped) {
  if (state.seq <= state_.seq) return false;
  const double before = time_at(now_us);
  const auto dancers = state_.dancers;
  state_ = state;
  jumped = std::abs(time_at(now_us) - before) > 1e-6 || dancers != state_.dancers;
  return true;
}

double Clock::loop_start() const { return timeline_.bar_start(state_.loop->from_bar); }
double Clock::loop_end() const { return timeline_.bar_end(state_.loop->to_bar); }

double Clock::time_at(std::uint64_t now_us) const {
  if (!state_.playing) return state_.time;
  const double elapsed =
      now_us > state_.at_us ? static_cast<double>(now_us - state_.at_us) / 1e6 : 0.0;
  double t = state_.time + state_.tempo * elapsed;
  if (state_.loop) {
    const double lo = loop_start(), hi = loop_end();
    if (hi > lo && t >= hi) t = lo + std::fmod(t - lo, hi - lo);
    return t;
  }
  return std::min(t, timeline_.duration);
}

void Clock::rebase(std::uint64_t now_us) {
  state_.time = time_at(now_us);
  state_.at_us = std::max(now_us, state_.at_us);
}

bool Clock::past_end(std::uint64_t now_us) const {
  return state_.playing && !state_.loop && time_at(now_us) >= timeline_.duration;
}

bool Clock::settle(std::uint64_t now_us) {
  if (!past_end(now_us)) return false;
  rebase(now_us);
  state_.playing = false;
  ++state_.seq;
  return true;
}

std::vector<std::size_t> Clock::chosen() const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < timeline_.dancers.size(); ++i)
    if (std::find(state_.dancers.begin(), state_.dancers.end(), timeline_.dancers[i].id) !=
        state_.dancers.end())
      out.push_back(i);
  return out;
}

Clock::Applied Clock::apply(const proto::ControlBody& body, std::uint64_t now_us) {
  rebase(now_us);
  ++state_.seq;
  Applied a;
  auto jump = [&](double t) {
    t = std::clamp(t, 0.0, timeline_.duration);
    if (state_.loop && (t < loop_start() || t >= loop_end())) state_.loop.reset();
    if (t != state_.time) a.discontinuity = true;
    state_.time = t;
  };
  std::visit(
      proto::Exhaustive{
          [&](const proto::Play&) {
            // at the end without a loop, play starts over
            if (!state_.loop && state_.time >= timeline_.duration && timeline_.duration > 0) {
              state_.time = 0.0;
              a.discontinuity = true;
            }
            state_.playing = true;
          },
          [&](const proto::Pause&) { state_.playing = false; },
          [&](const proto::Seek& m) {
            if (m.time) {
              jump(*m.time);
            } else {
              const auto& b = timeline_.bars[static_cast<std::size_t>(m.bar - 1)];
              jump(b.start + (m.count - 1.0) * b.duration / b.counts);
            }
          },
          [&](const proto::Tempo& m) {
            state_.tempo = std::clamp(m.factor, proto::kMinTempo, proto::kMaxTempo);
          },
          [&](const proto::Loop& m) {
            state_.loop = m.range;
            if (state_.loop && (state_.time < loop_start() || state_.time >= loop_end())) {
              state_.time = loop_start();
              a.discontinuity = true;
            }
          },
          [&](const proto::Effort& m) { state_.effort = m.effort; },
          [&](const proto::Choose& m) {
            std::vector<std::string> ids;
            for (const auto& d : timeline_.dancers)
              if (std::find(m.ids.begin(), m.ids.end(), d.id) != m.ids.end()) ids.push_back(d.id);
            if (ids != state_.dancers) a.discontinuity = true;
            state_.dancers = std::move(ids);
          },
          [&](const proto::MusicAloud& m) { state_.music_aloud = m.tablets; }},
      body);
  return a;
}

}  // namespace server::rooms
