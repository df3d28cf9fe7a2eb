// The shared mode's glue between the room rows (rooms::SharedRooms, PostgreSQL) and this
// instance's rooms (rooms::Registry): present only with `serve --store postgresql://...`.
//
// Contract:
//  - A room exists where its row exists; an instance makes its local Room (compiled revision,
//    a shard, the row's state) when a socket of the room arrives (local()), and ticks it from
//    the state it last adopted.
//  - A conductor's control is applied on the row in one transaction (on this object's worker
//    thread, never on an I/O thread); the committed state goes to the local room at once and to
//    every other instance by the row's announcement. A failure answers the conductor with error
//    4008 (`internal`) and changes nothing.
//  - Announcements: a newer state is adopted by the local room, a deleted row closes it (4100),
//    a resync re-reads every local room's row.
//  - Presence (a thread, every rooms::kHeartbeatMs): this instance's rooms and their sockets
//    are recorded; each local room learns the sockets elsewhere (for room_full across
//    instances, as of the last heartbeats); a room with no socket on any instance for
//    --room-expiry seconds ends everywhere. A local room with no socket here is dropped from
//    this instance after the same time (its row lives on while others hold sockets).
#pragma once

#include <boost/asio/thread_pool.hpp>

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "server/rooms/room.hpp"
#include "server/rooms/shared.hpp"

namespace server {

struct Service;

class ScaleOut {
 public:
  ScaleOut(Service& s, std::unique_ptr<rooms::SharedRooms> rows);
  ~ScaleOut();
  rooms::SharedRooms& rows() { return *rows_; }
  // Starts hearing the rows' announcements and the presence heartbeat.
  void listen();
  // Stops both and finishes the controls in progress: nothing touches a room after it returns
  // (serve() calls it before destroying the shards' handlers). Idempotent.
  void stop();
  // This instance's Room of room `id`, made from its row when there is none yet; nullptr when
  // there is no such row (or this instance has its maximum of rooms). Throws StoreError.
  std::shared_ptr<rooms::Room> local(const std::string& id);

 private:
  // A conductor's control on the room's row, or (no control, no peer) the room's pause at its
  // end (rooms::Relay).
  void control(std::shared_ptr<rooms::Room> room, std::shared_ptr<rooms::Peer> from,
               std::optional<proto::Control> c);
  void heartbeat_loop();
  Service& s_;
  std::unique_ptr<rooms::SharedRooms> rows_;
  boost::asio::thread_pool work_{1};
  std::mutex stop_mu_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;
  std::map<std::string, std::chrono::steady_clock::time_point> idle_since_;  // heartbeat thread
  std::thread heartbeat_;
};

}  // namespace server
