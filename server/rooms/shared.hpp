// Rooms shared by many instances of the service (the PostgreSQL mode): the room rows (id, score
// revision, tick rate, state, seq) and the announcements of their changes. The SQLite mode has
// no SharedRooms: its rooms live in one process (server/rooms/registry.hpp).
//
// Contract:
//  - A room's state is its row's: control() applies one control in one transaction on the row
//    (seq + 1) and announces the new state to every instance; it returns after the commit.
//    Two conductors on two instances are ordered by the row.
//  - Every instance that holds sockets of a room hears each announced state (on_state), in
//    commit order, and ticks the room locally from it: nothing per frame crosses the network.
//  - After the announcements were interrupted (the database was unreachable), on_resync asks
//    the instance to re-read the rooms it holds (an announcement may have been missed).
//  - Failures throw storage::StoreError (HTTP 503, WebSocket error 4008); thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "proto/messages.hpp"

namespace server::rooms {

struct RoomRow {
  std::string id;
  proto::ScoreRef score;  // id, revision, title
  double tick_rate = 60.0;
  std::int64_t created_us = 0;
  proto::RoomState state;
  std::string avatar;  // the stored avatar its dancers are solved on; empty: the service's
};

inline constexpr int kHeartbeatMs = 1000;                // presence rows are refreshed this often
inline constexpr std::int64_t kPresenceStaleUs = 3000000;  // an instance silent this long is gone

class SharedRooms {
 public:
  virtual ~SharedRooms() = default;
  virtual void create(const RoomRow& row) = 0;
  virtual std::optional<RoomRow> get(const std::string& id) = 0;
  virtual std::vector<RoomRow> list() = 0;  // oldest first
  // Deletes the row (and announces it: on_deleted everywhere); false when absent.
  virtual bool remove(const std::string& id) = 0;
  // Deletes the rows of a score's rooms (the score was deleted), announcing each.
  virtual void remove_score(const std::string& score_id) = 0;
  // Locks the row, replaces its state by apply(state) (whose seq must be the old one + 1),
  // commits and announces it; an apply that returns the state with its seq unchanged changes
  // and announces nothing. nullopt when the room does not exist.
  virtual std::optional<proto::RoomState> control(
      const std::string& id,
      const std::function<proto::RoomState(const proto::RoomState&)>& apply) = 0;

  // Presence: records that this instance holds `local` (room id, its sockets here) now, marks
  // those rooms with sockets active, forgets this instance's rows of other rooms and the rows
  // of instances silent for kPresenceStaleUs, and ends (deletes and announces) the rooms with
  // no socket on any instance for `expiry_us`. Returns the ended rooms' ids.
  virtual std::vector<std::string> heartbeat(
      const std::vector<std::pair<std::string, std::size_t>>& local, std::int64_t expiry_us) = 0;
  // The sockets of room `id` on the other instances, by their last heartbeats.
  virtual std::size_t sockets_elsewhere(const std::string& id) = 0;

  struct Listener {
    std::function<void(const std::string& id, const proto::RoomState&)> on_state;
    std::function<void(const std::string& id)> on_deleted;
    std::function<void()> on_resync;
  };
  // Starts hearing announcements (on a thread of the implementation); call once.
  virtual void listen(Listener l) = 0;
  // Stops hearing them: no callback runs after it returns.
  virtual void stop_listening() = 0;
};

// The row's state as JSON text and back (exact: doubles round-trip). from_json throws
// std::runtime_error on text that is not such a state.
std::string state_to_json(const proto::RoomState& s);
proto::RoomState state_from_json(const std::string& text);

}  // namespace server::rooms
