// The room rows of the PostgreSQL mode (rooms::SharedRooms on libpq): table `rooms` (schema
// version 2 of pg_store.hpp), announcements on channel `arabesque_rooms` (NOTIFY inside the
// transaction, so they are delivered in commit order and only for committed changes).
//
// Contract, besides SharedRooms':
//  - Its own two connections: one for the row transactions (under a mutex, reconnecting as
//    PgStore's), one LISTENing on the listener's thread, which reconnects by itself every
//    250 ms while the server is unreachable and calls on_resync after each (re)connection.
//  - A payload is "<room id> <instance> <state JSON>", or "<room id> <instance> deleted";
//    `instance` is a random tag of the PgRooms that committed it, whose own listener skips it
//    (the committing instance hands the state to its room itself, with the conductor's reply).
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include "server/rooms/shared.hpp"
#include "server/storage/pg_common.hpp"

namespace server::storage {

class PgRooms final : public rooms::SharedRooms {
 public:
  explicit PgRooms(const std::string& uri);  // connects on first use; open PgStore first
  ~PgRooms() override;

  void create(const rooms::RoomRow& row) override;
  std::optional<rooms::RoomRow> get(const std::string& id) override;
  std::vector<rooms::RoomRow> list() override;
  bool remove(const std::string& id) override;
  void remove_score(const std::string& score_id) override;
  std::optional<proto::RoomState> control(
      const std::string& id,
      const std::function<proto::RoomState(const proto::RoomState&)>& apply) override;
  std::vector<std::string> heartbeat(const std::vector<std::pair<std::string, std::size_t>>& local,
                                     std::int64_t expiry_us) override;
  std::size_t sockets_elsewhere(const std::string& id) override;
  void listen(Listener l) override;
  void stop_listening() override;

 private:
  void listen_loop();
  void announce(pg_conn* c, const std::string& id, const std::string& what);
  const std::string uri_;
  const std::string instance_;
  pg::Connection db_;
  Listener listener_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace server::storage
