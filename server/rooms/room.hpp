// A room: one score revision played by one server-side clock, streamed to every member.
//
// Threading and lifetime:
//  - All of a room's state lives on its strand; the public functions post to it and may be
//    called from any thread. A room is owned by the Registry (shared_ptr) and keeps itself
//    alive while its timer runs (shared_from_this).
//  - Members are Peers (the WebSocket sessions), held weakly: a peer that went away is simply
//    skipped and pruned. A room runs on one I/O shard (server/io_pool.hpp), a single thread,
//    and its peers' sockets run on that same shard (the service moves a socket there at the
//    upgrade), so the room calls Peer methods directly, in order; they must not block.
//  - Each tick (1 / tick_rate s, drift-free) the room samples every chosen dancer once, encodes
//    the frame once, and hands the same immutable buffer to every member: all members get the
//    same frame_index for a tick (a slow member may skip frames, never get different ones).
//  - Nothing per tick grows with the number of sockets beyond pushing the shared frame to each
//    member and that socket's own write.
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "proto/frame.hpp"
#include "proto/messages.hpp"
#include "server/metrics.hpp"
#include "server/rooms/clock.hpp"
#include "server/scores/compiled.hpp"
#include "server/ws/wire_frame.hpp"

namespace server::rooms {

// A member of a room. Every method is called on the room's shard, which is also the peer's.
class Peer {
 public:
  virtual ~Peer() = default;
  // JSON text (hello, state, error): delivered in call order with the frames, never dropped.
  virtual void deliver_text(std::shared_ptr<const std::string> text) = 0;
  // A binary frame, already framed for the wire (the same bytes for every member): may replace
  // an undelivered older frame (latest wins).
  virtual void push_frame(const std::shared_ptr<const ws::WireFrame>& frame) = 0;
  // The room ends: close the socket with `code` (4100 room_closed, 1001 going away).
  virtual void close_from_room(std::uint16_t code, std::string reason) = 0;
};

struct RoomInfo {
  std::string id;
  proto::ScoreRef score;
  double tick_rate = 60.0;
  std::size_t clients = 0;
  std::int64_t created_us = 0;
  std::size_t capacity = 0;  // the WebSockets the room admits (all instances together)
  proto::Aloud music_aloud = proto::Aloud::conductor;  // the state's (GET /api/rooms/{id})
  std::string avatar;  // the stored avatar its dancers are solved on; empty: the service's
};

// The hello's avatar_url of a room on the service's avatar (serve --avatar's, else the
// generated dancer: server/http/api.cpp).
inline constexpr const char* kServiceAvatarUrl = "/api/avatar.glb";
// The hello's avatar_url of a room on the stored avatar `id` (POST /api/avatars).
inline std::string stored_avatar_url(const std::string& id) { return "/api/avatars/" + id; }

// The WebSockets one room admits (serve --room-capacity; with --store, across every instance).
inline constexpr std::size_t kDefaultRoomCapacity = 64;
inline constexpr std::size_t kMaxRoomCapacity = 4096;

class Room;

// The shared mode (server/rooms/shared.hpp): a conductor's control that passed the checks goes
// to the relay instead of the room's own clock; the relay applies it on the room's row and hands
// the committed state back with adopt(), or an error with reply_error(). A room that plays past
// its end without a loop calls the relay once per state with no control and no peer: the relay
// pauses the row at the end (Clock::settle) unless another instance did it first.
using Relay = std::function<void(std::shared_ptr<Room> room, std::shared_ptr<Peer> from,
                                 std::optional<proto::Control> c)>;

class Room : public std::enable_shared_from_this<Room> {
 public:
  // `ex`: the room's I/O shard (server/io_pool.hpp); its WebSockets are moved there too.
  // `phase` in [0, 1): where in each period the room ticks, as a fraction of the period (rooms
  // on different shards tick at different phases, so their bursts of writes do not coincide).
  Room(boost::asio::any_io_executor ex, std::string id, proto::ScoreRef score,
       std::shared_ptr<const scores::Compiled> compiled, double tick_rate, Metrics& metrics,
       double phase = 0.0);

  // A room in `state` (read from its row) whose controls go to `relay` (the shared mode). Such
  // a room does not pause itself at the end of the score (a state change is a row's): it asks
  // the relay to, and holds the last pose until the paused state comes back. An empty relay:
  // an in-process room that starts in `state` (POST /api/rooms's settings).
  Room(boost::asio::any_io_executor ex, std::string id, proto::ScoreRef score,
       std::shared_ptr<const scores::Compiled> compiled, double tick_rate, Metrics& metrics,
       double phase, proto::RoomState state, std::int64_t created_us, Relay relay);

  void start();  // starts the tick timer
  // Adds a member: it gets the hello now and frames from the next tick. A full room (its
  // members and the sockets elsewhere reach the capacity) closes the peer with 4101.
  void join(std::shared_ptr<Peer> peer, proto::Role role);
  void leave(const Peer* peer);
  // A parsed control message from a conductor: checked against the score, applied, answered
  // (the sender's state copy carries the message's id; errors go to the sender only).
  void control(std::shared_ptr<Peer> from, proto::Control c);
  // The score's recording for the hello (none: no music); the members get a `music` message.
  void set_music(std::optional<proto::MusicRef> music);
  // Takes a state committed on the room's row when it is newer than the room's (seq), sends it to
  // the members, and to `sender` (if any) as the reply to its control `id` (the current state
  // when an announcement of a newer one came first).
  void adopt(proto::RoomState state, std::shared_ptr<Peer> sender = {}, proto::ClientId id = {});
  // The error answering `to`'s control `id`.
  void reply_error(std::shared_ptr<Peer> to, proto::Error e, proto::ClientId id);
  const Timeline& timeline() const { return compiled_->timeline; }
  // The shared mode: sockets of this room on the other instances (their last heartbeats); a
  // join counts them against the capacity. Any thread.
  void set_elsewhere(std::size_t n) { elsewhere_ = n; }
  // The WebSockets the room admits, 1..kMaxRoomCapacity (default kDefaultRoomCapacity). Before
  // start().
  void set_capacity(std::size_t n) { capacity_ = n; }
  // The stored avatar whose proportions `compiled` was solved on (POST /api/avatars), which the
  // hello's avatar_url names; empty (the default): the service's avatar. Before start().
  void set_avatar(std::string id) { avatar_ = std::move(id); }
  // Closes every member with `code` and stops ticking.
  void close(std::uint16_t code, std::string reason);

  RoomInfo info() const;  // any thread
  // The shard the room runs on (any thread).
  boost::asio::any_io_executor executor() const { return strand_.get_inner_executor(); }
  const std::string& id() const { return id_; }
  const std::string& score_id() const { return score_.id; }

 private:
  struct Member {
    std::weak_ptr<Peer> peer;  // expired: pruned at the next tick
    Peer* key;                 // the same peer; used by tick() after the pruning
  };
  void update_info();  // info_clients_ = members_.size(), info_aloud_ = the state's
  void schedule();
  void tick();
  void broadcast_state(const Peer* sender, const proto::ClientId& id);
  std::uint64_t now_us() const;

  boost::asio::strand<boost::asio::any_io_executor> strand_;
  boost::asio::steady_timer timer_;
  const std::string id_;
  const proto::ScoreRef score_;
  const std::shared_ptr<const scores::Compiled> compiled_;
  const double tick_rate_;
  const double phase_;
  Metrics& metrics_;
  Clock clock_;
  const Relay relay_;
  std::uint64_t settle_asked_ = ~std::uint64_t{0};  // the state's seq the relay was asked to settle
  std::vector<Member> members_;
  std::optional<proto::MusicRef> music_;
  std::uint32_t frame_index_ = 0;
  bool discontinuity_ = true;  // the first frame
  double last_time_ = 0.0;
  bool closed_ = false;
  std::chrono::steady_clock::time_point next_tick_;
  std::vector<std::array<proto::Quat, engine::skeleton::kJointCount>>
      rotations_;                           // per chosen dancer, reused each tick
  std::vector<proto::DancerPose> poses_;  // per chosen dancer, reused each tick
  std::vector<glm::quat> sample_;

  std::atomic<std::size_t> elsewhere_{0};
  std::size_t capacity_ = kDefaultRoomCapacity;
  std::string avatar_;
  mutable std::mutex info_mu_;  // guards info_clients_ for info()
  std::size_t info_clients_ = 0;
  proto::Aloud info_aloud_ = proto::Aloud::conductor;
  const std::int64_t created_us_;
};

}  // namespace server::rooms
