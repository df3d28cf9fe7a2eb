// The live rooms of the service, by id. Thread-safe (one mutex); rooms do their own work on
// their strands.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "server/rooms/room.hpp"

namespace server::rooms {

inline constexpr std::size_t kMaxRooms = 64;

class Registry {
 public:
  explicit Registry(Metrics& m) : metrics_(m) {}
  // Adds and starts a room; nullptr when kMaxRooms rooms exist already.
  std::shared_ptr<Room> add(std::shared_ptr<Room> room);
  // The room already registered under room->id(), else adds and starts `room` as add() does.
  std::shared_ptr<Room> add_or_get(std::shared_ptr<Room> room);
  std::shared_ptr<Room> get(const std::string& id) const;
  std::vector<std::shared_ptr<Room>> list() const;
  // Removes and closes the room with `code`; false when absent.
  bool remove(const std::string& id, std::uint16_t code);
  // Removes and closes every room of a score (the score was deleted): 4100.
  void remove_score(const std::string& score_id);
  // Gives every room of a score its (new, or no) recording.
  void set_music(const std::string& score_id, const std::optional<proto::MusicRef>& music);
  // Closes every room (shutdown): 1001.
  void close_all(std::uint16_t code);

 private:
  Metrics& metrics_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<Room>> rooms_;
};

}  // namespace server::rooms
