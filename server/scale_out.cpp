#include "server/scale_out.hpp"

#include <boost/asio/post.hpp>

#include <chrono>
#include <iostream>

#include "server/service.hpp"

namespace server {

ScaleOut::ScaleOut(Service& s, std::unique_ptr<rooms::SharedRooms> rows)
    : s_(s), rows_(std::move(rows)) {}

ScaleOut::~ScaleOut() { stop(); }

void ScaleOut::stop() {
  {
    std::lock_guard lock(stop_mu_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
  work_.join();
  rows_->stop_listening();
}

void ScaleOut::heartbeat_loop() {
  const auto expiry = std::chrono::duration<double>(s_.config.room_expiry_s);
  std::unique_lock stop(stop_mu_);
  while (!stop_cv_.wait_for(stop, std::chrono::milliseconds(rooms::kHeartbeatMs),
                            [&] { return stopping_; })) {
    std::vector<std::pair<std::string, std::size_t>> local;
    const auto now = std::chrono::steady_clock::now();
    for (const auto& r : s_.rooms.list()) {
      const std::size_t n = r->info().clients;
      local.emplace_back(r->id(), n);
      if (n > 0) {
        idle_since_.erase(r->id());
      } else if (auto [it, fresh] = idle_since_.try_emplace(r->id(), now);
                 !fresh && now - it->second > expiry) {
        // nobody here for the expiry time: this instance stops ticking it
        s_.rooms.remove(r->id(), static_cast<std::uint16_t>(proto::ErrorCode::room_closed));
        idle_since_.erase(it);
      }
    }
    try {
      for (const auto& id :
           rows_->heartbeat(local, static_cast<std::int64_t>(s_.config.room_expiry_s * 1e6)))
        s_.rooms.remove(id, static_cast<std::uint16_t>(proto::ErrorCode::room_closed));
      for (const auto& r : s_.rooms.list()) r->set_elsewhere(rows_->sockets_elsewhere(r->id()));
    } catch (const storage::StoreError& e) {
      // the database is unreachable: the rooms play on; the next heartbeat tries again
    }
  }
}

void ScaleOut::listen() {
  rooms::SharedRooms::Listener l;
  l.on_state = [this](const std::string& id, const proto::RoomState& st) {
    if (auto r = s_.rooms.get(id)) r->adopt(st);
  };
  l.on_deleted = [this](const std::string& id) {
    s_.rooms.remove(id, static_cast<std::uint16_t>(proto::ErrorCode::room_closed));
  };
  l.on_resync = [this] {
    for (const auto& r : s_.rooms.list()) {
      try {
        if (auto row = rows_->get(r->id()))
          r->adopt(row->state);
        else
          s_.rooms.remove(r->id(), static_cast<std::uint16_t>(proto::ErrorCode::room_closed));
      } catch (const storage::StoreError& e) {
        std::cerr << "arabesque serve: cannot re-read room " << r->id() << ": " << e.what()
                  << std::endl;
      }
    }
  };
  rows_->listen(std::move(l));
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

std::shared_ptr<rooms::Room> ScaleOut::local(const std::string& id) {
  if (auto r = s_.rooms.get(id)) return r;
  const auto row = rows_->get(id);
  if (!row) return nullptr;
  const auto rev = s_.store->get(row->score.id, row->score.revision);
  if (!rev) return nullptr;
  // solved on the row's avatar (a stored one, or the service's)
  auto compiled = s_.compiled_on(*rev, row->avatar).compiled;
  if (!compiled) return nullptr;
  const std::size_t elsewhere = rows_->sockets_elsewhere(id);
  const std::size_t shard = s_.io.next_room_index();
  auto room = std::make_shared<rooms::Room>(
      s_.io.context(shard).get_executor(), row->id, row->score, compiled, row->tick_rate,
      s_.metrics, static_cast<double>(shard) / static_cast<double>(s_.io.size()), row->state,
      row->created_us,
      [this](std::shared_ptr<rooms::Room> r, std::shared_ptr<rooms::Peer> from,
             std::optional<proto::Control> c) {
        control(std::move(r), std::move(from), std::move(c));
      });
  room->set_elsewhere(elsewhere);
  room->set_capacity(s_.config.room_capacity);
  room->set_avatar(row->avatar);
  return s_.rooms.add_or_get(room);
}

void ScaleOut::control(std::shared_ptr<rooms::Room> room, std::shared_ptr<rooms::Peer> from,
                       std::optional<proto::Control> c) {
  boost::asio::post(
      work_, [this, room = std::move(room), from = std::move(from), c = std::move(c)]() mutable {
        const proto::ClientId id = c ? c->id : proto::ClientId{};
        try {
          const auto st = rows_->control(room->id(), [&](const proto::RoomState& old) {
            rooms::Clock k(room->timeline(), old);
            if (c)
              k.apply(c->body, rooms::realtime_us());
            else
              k.settle(rooms::realtime_us());  // unchanged (same seq) when another instance settled it
            return k.state();
          });
          if (st)
            room->adopt(*st, std::move(from), id);
          else if (from)
            room->reply_error(std::move(from),
                              {proto::ErrorCode::internal, "the room no longer exists"}, id);
        } catch (const storage::StoreError& e) {
          s_.metrics.storage_errors++;
          // a settle is asked again by no one: the room holds its end until the next control
          if (from)
            room->reply_error(std::move(from),
                              {proto::ErrorCode::internal,
                               "the database is unreachable; nothing was changed: retry"},
                              id);
        }
      });
}

}  // namespace server
