// A room's clock: the server-side playback state of one room (proto::RoomState) and the
// control messages that change it. Pure: no I/O, no engine, so that it is fuzzed together with
// proto::parse_control (tests/fuzz/control_message_fuzz.cpp).
//
// Contract:
//  - Times are score seconds (tempo factor 1); `now_us` is CLOCK_REALTIME microseconds. Calls
//    must pass non-decreasing `now_us` (an earlier one counts as no time elapsed).
//  - time_at() is within [0, duration] without a loop and within [start of from_bar, end of
//    to_bar) with one; while playing it advances tempo score-seconds per wall second.
//  - apply() takes a control that passed proto::check_control against this timeline; it always
//    increases `seq` by 1 (every control gets a state reply) and rebases `time`/`at_us` to now.
//  - Not thread-safe: the room calls it on its strand.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "proto/messages.hpp"

namespace server::rooms {

// CLOCK_REALTIME now, microseconds since the epoch: the time base of every room state (`at_us`),
// the same on every instance whose clock is synchronised (NTP).
inline std::uint64_t realtime_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

struct Timeline {
  double duration = 0.0;               // seconds, >= 0
  std::vector<proto::Bar> bars;        // bar i+1 at index i; never empty
  std::vector<proto::Dancer> dancers;  // the hello's dancers; never empty
  double music_offset = 0.0;           // recording time of score time 0 (the hello's music)
  double bar_start(int bar) const;     // bar in 1..bars.size()
  double bar_end(int bar) const;
};

class Clock {
 public:
  // Paused at 0, tempo 1, no loop, no effort override, every dancer chosen.
  Clock(Timeline t, std::uint64_t now_us);
  // A clock in `state` (one read back from a room row: server/rooms/shared.hpp).
  Clock(Timeline t, proto::RoomState state);

  // Takes `state` when its seq is newer than the clock's (a state applied by another instance);
  // true when it did. The state's discontinuity: `jumped` is set when the score time at
  // `now_us` or the chosen dancers differ from what the old state gave.
  bool adopt(const proto::RoomState& state, std::uint64_t now_us, bool& jumped);

  const proto::RoomState& state() const { return state_; }
  const Timeline& timeline() const { return timeline_; }
  double time_at(std::uint64_t now_us) const;

  struct Applied {
    bool discontinuity = false;  // the next frame does not continue the previous one
  };
  Applied apply(const proto::ControlBody& body, std::uint64_t now_us);

  // Playing past the end without a loop pauses at the end: returns true when that changed the
  // state (seq + 1), so the room broadcasts it.
  bool settle(std::uint64_t now_us);
  // Playing, without a loop, at or past the end: what settle() would pause.
  bool past_end(std::uint64_t now_us) const;

  // Indices into timeline().dancers of the chosen dancers, ascending.
  std::vector<std::size_t> chosen() const;

 private:
  void rebase(std::uint64_t now_us);
  double loop_start() const;
  double loop_end() const;
  Timeline timeline_;
  proto::RoomState state_;
};

}  // namespace server::rooms
