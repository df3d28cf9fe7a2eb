#include "server/rooms/registry.hpp"

namespace server::rooms {

std::shared_ptr<Room> Registry::add(std::shared_ptr<Room> room) {
  {
    std::lock_guard lock(mu_);
    if (rooms_.size() >= kMaxRooms) return nullptr;
    rooms_[room->id()] = room;
    metrics_.rooms = static_cast<std::int64_t>(rooms_.size());
  }
  room->start();
  return room;
}

std::shared_ptr<Room> Registry::add_or_get(std::shared_ptr<Room> room) {
  {
    std::lock_guard lock(mu_);
    if (auto it = rooms_.find(room->id()); it != rooms_.end()) return it->second;
    if (rooms_.size() >= kMaxRooms) return nullptr;
    rooms_[room->id()] = room;
    metrics_.rooms = static_cast<std::int64_t>(rooms_.size());
  }
  room->start();
  return room;
}

std::shared_ptr<Room> Registry::get(const std::string& id) const {
  std::lock_guard lock(mu_);
  auto it = rooms_.find(id);
  return it == rooms_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<Room>> Registry::list() const {
  std::lock_guard lock(mu_);
  std::vector<std::shared_ptr<Room>> out;
  for (const auto& [id, r] : rooms_) out.push_back(r);
  return out;
}

bool Registry::remove(const std::string& id, std::uint16_t code) {
  std::shared_ptr<Room> r;
  {
    std::lock_guard lock(mu_);
    auto it = rooms_.find(id);
    if (it == rooms_.end()) return false;
    r = it->second;
    rooms_.erase(it);
    metrics_.rooms = static_cast<std::int64_t>(rooms_.size());
  }
  r->close(code, "room closed");
  return true;
}

void Registry::set_music(const std::string& score_id,
                         const std::optional<proto::MusicRef>& music) {
  std::lock_guard lock(mu_);
  for (const auto& [id, room] : rooms_)
    if (room->score_id() == score_id) room->set_music(music);
}

void Registry::remove_score(const std::string& score_id) {
  std::vector<std::shared_ptr<Room>> gone;
  {
    std::lock_guard lock(mu_);
    for (auto it = rooms_.begin(); it != rooms_.end();) {
      if (it->second->score_id() == score_id) {
        gone.push_back(it->second);
        it = rooms_.erase(it);
      } else {
        ++it;
      }
    }
    metrics_.rooms = static_cast<std::int64_t>(rooms_.size());
  }
  for (auto& r : gone)
    r->close(static_cast<std::uint16_t>(proto::ErrorCode::room_closed), "score deleted");
}

void Registry::close_all(std::uint16_t code) {
  std::map<std::string, std::shared_ptr<Room>> all;
  {
    std::lock_guard lock(mu_);
    all.swap(rooms_);
    metrics_.rooms = 0;
  }
  for (auto& [id, r] : all) r->close(code, "server shutting down");
}

}  // namespace server::rooms
