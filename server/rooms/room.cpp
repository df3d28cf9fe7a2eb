#include "server/rooms/room.hpp"

#include <boost/asio/post.hpp>

#include <algorithm>

#include "server/ws/send_batch.hpp"

namespace server::rooms {

namespace net = boost::asio;

Room::Room(net::any_io_executor ex, std::string id, proto::ScoreRef score,
           std::shared_ptr<const scores::Compiled> compiled, double tick_rate, Metrics& metrics,
           double phase)
    : Room(std::move(ex), std::move(id), std::move(score), compiled, tick_rate, metrics, phase,
           Clock(compiled->timeline, realtime_us()).state(),
           static_cast<std::int64_t>(realtime_us()), Relay{}) {}

Room::Room(net::any_io_executor ex, std::string id, proto::ScoreRef score,
           std::shared_ptr<const scores::Compiled> compiled, double tick_rate, Metrics& metrics,
           double phase, proto::RoomState state, std::int64_t created_us, Relay relay)
    : strand_(net::make_strand(ex)),
      timer_(strand_),
      id_(std::move(id)),
      score_(std::move(score)),
      compiled_(std::move(compiled)),
      tick_rate_(tick_rate),
      phase_(phase),
      metrics_(metrics),
      clock_(compiled_->timeline, std::move(state)),
      relay_(std::move(relay)),
      sample_(engine::skeleton::kJointCount),
      info_aloud_(clock_.state().music_aloud),
      created_us_(created_us) {}

std::uint64_t Room::now_us() const { return realtime_us(); }

void Room::start() {
  net::post(strand_, [self = shared_from_this()] {
    // Ticks are aligned to a grid of the period on the steady clock (offset by the phase), so
    // rooms of one rate and phase tick together: a shard then wakes once per period for all of
    // its rooms and the sockets' writes go out in one burst (fewer wake-ups of the shard and of
    // the receivers).
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / self->tick_rate_));
    const auto offset = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(self->phase_ / self->tick_rate_));
    const auto now = std::chrono::steady_clock::now().time_since_epoch() - offset;
    self->next_tick_ = std::chrono::steady_clock::time_point(now - now % period + offset);
    self->tick();
  });
}

void Room::schedule() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / tick_rate_));
  next_tick_ += period;
  const auto now = std::chrono::steady_clock::now();
  if (next_tick_ + period < now) next_tick_ = now + period;  // fell behind: skip, do not burst
  timer_.expires_at(next_tick_);
  timer_.async_wait([self = shared_from_this()](boost::system::error_code ec) {
    if (!ec && !self->closed_) self->tick();
  });
}

void Room::tick() {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t now = now_us();
  if (!relay_) {
    if (clock_.settle(now)) broadcast_state(nullptr, {});
  } else if (clock_.past_end(now) && settle_asked_ != clock_.state().seq) {
    settle_asked_ = clock_.state().seq;
    relay_(shared_from_this(), nullptr, std::nullopt);
  }
  const double t = clock_.time_at(now);
  const proto::RoomState& st = clock_.state();
  if (st.playing && t < last_time_) discontinuity_ = true;  // loop wrap-around

  // prune members that went away
  const std::size_t before = members_.size();
  members_.erase(std::remove_if(members_.begin(), members_.end(),
                                [](const Member& m) { return m.peer.expired(); }),
                 members_.end());
  if (members_.size() != before) update_info();
  if (!members_.empty()) {
    const auto chosen = clock_.chosen();
    rotations_.resize(chosen.size());
    poses_.resize(chosen.size());
    engine::motion::EffortOverride eo;
    if (st.effort.weight) eo.weight = static_cast<float>(*st.effort.weight);
    if (st.effort.time) eo.time = static_cast<float>(*st.effort.time);
    if (st.effort.space) eo.space = static_cast<float>(*st.effort.space);
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      glm::vec3 root{0.0f};
      compiled_->motion.sample(chosen[i], t, eo, sample_, root);
      for (std::size_t j = 0; j < engine::skeleton::kJointCount; ++j)
        rotations_[i][j] = {sample_[j].x, sample_[j].y, sample_[j].z, sample_[j].w};
      poses_[i].dancer = static_cast<std::uint8_t>(chosen[i]);
      poses_[i].root = {root.x, root.y, root.z};
      poses_[i].rotations = rotations_[i];
    }
    proto::FrameHeader h;
    h.flags = static_cast<std::uint16_t>((st.playing ? proto::kFlagPlaying : 0) |
                                         (discontinuity_ ? proto::kFlagDiscontinuity : 0));
    h.frame_index = frame_index_;
    h.score_time = t;
    h.send_time_us = now_us();
    // framed once for the wire: every member writes these same bytes
    auto frame = std::make_shared<ws::WireFrame>(
        ws::WireFrame::binary(proto::frame_size(chosen.size(), engine::skeleton::kJointCount)));
    const auto r =
        proto::encode_frame(h, engine::skeleton::kJointCount, poses_, frame->payload());
    if (r) {
      const std::shared_ptr<const ws::WireFrame> shared = std::move(frame);
      // The members were pruned above and none can go away during this loop (a peer is
      // destroyed only when the last of its handlers on this thread is released, and
      // push_frame releases none), so the raw pointers need no weak_ptr::lock per member.
      // The sockets' sends of this tick go to the kernel together (one io_uring submission,
      // where allowed: server/ws/send_batch.hpp), before this handler returns.
      auto& batch = ws::SendBatch::local();
      batch.begin();
      for (const auto& m : members_) m.key->push_frame(shared);
      batch.flush();
      discontinuity_ = false;
    }
  }
  ++frame_index_;
  last_time_ = t;
  metrics_.observe_tick(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  schedule();
}

void Room::join(std::shared_ptr<Peer> peer, proto::Role role) {
  net::post(strand_, [self = shared_from_this(), peer = std::move(peer), role] {
    if (self->closed_) {
      peer->close_from_room(static_cast<std::uint16_t>(proto::ErrorCode::room_closed),
                            "room closed");
      return;
    }
    if (self->members_.size() + self->elsewhere_ >= self->capacity_) {
      peer->close_from_room(static_cast<std::uint16_t>(proto::ErrorCode::room_full), "room full");
      return;
    }
    proto::Hello h;
    h.room = self->id_;
    h.score = self->score_;
    h.role = role;
    h.tick_rate = self->tick_rate_;
    h.avatar_url = self->avatar_.empty() ? std::string(kServiceAvatarUrl)
                                         : stored_avatar_url(self->avatar_);
    h.skeleton = self->compiled_->joints;
    h.dancers = self->compiled_->timeline.dancers;
    h.duration = self->compiled_->timeline.duration;
    h.bars = self->compiled_->timeline.bars;
    h.music = self->music_;
    h.music_offset = self->compiled_->timeline.music_offset;
    h.state = self->clock_.state();
    h.state.time = self->clock_.time_at(self->now_us());
    h.state.at_us = std::max(h.state.at_us, self->now_us());
    peer->deliver_text(std::make_shared<const std::string>(proto::hello_json(h)));
    self->members_.push_back({peer, peer.get()});
    self->update_info();
  });
}

void Room::set_music(std::optional<proto::MusicRef> music) {
  net::post(strand_, [self = shared_from_this(), music = std::move(music)] {
    self->music_ = music;
    if (self->closed_) return;
    const auto text = std::make_shared<const std::string>(
        proto::music_json(self->music_, self->compiled_->timeline.music_offset));
    for (const auto& m : self->members_)
      if (auto p = m.peer.lock()) p->deliver_text(text);
  });
}

void Room::leave(const Peer* peer) {
  net::post(strand_, [self = shared_from_this(), peer] {
    auto& m = self->members_;
    m.erase(std::remove_if(m.begin(), m.end(), [&](const Member& x) { return x.key == peer; }),
            m.end());
    self->update_info();
  });
}

void Room::control(std::shared_ptr<Peer> from, proto::Control c) {
  net::post(strand_, [self = shared_from_this(), from = std::move(from), c = std::move(c)] {
    if (self->closed_) return;
    const auto& tl = self->compiled_->timeline;
    if (auto err = proto::check_control(c, tl.bars, tl.duration, tl.dancers)) {
      from->deliver_text(std::make_shared<const std::string>(proto::error_json(*err, c.id)));
      return;
    }
    if (self->relay_) {
      self->relay_(self, from, std::move(c));
      return;
    }
    const auto applied = self->clock_.apply(c.body, self->now_us());
    if (applied.discontinuity) self->discontinuity_ = true;
    self->broadcast_state(from.get(), c.id);
  });
}

void Room::adopt(proto::RoomState state, std::shared_ptr<Peer> sender, proto::ClientId id) {
  net::post(strand_, [self = shared_from_this(), state = std::move(state),
                      sender = std::move(sender), id = std::move(id)] {
    if (self->closed_) return;
    bool jumped = false;
    if (self->clock_.adopt(state, self->now_us(), jumped)) {
      if (jumped) self->discontinuity_ = true;
      self->broadcast_state(sender.get(), id);
    } else if (sender) {
      sender->deliver_text(
          std::make_shared<const std::string>(proto::state_json(self->clock_.state(), id)));
    }
  });
}

void Room::reply_error(std::shared_ptr<Peer> to, proto::Error e, proto::ClientId id) {
  net::post(strand_, [self = shared_from_this(), to = std::move(to), e = std::move(e),
                      id = std::move(id)] {
    if (!self->closed_)
      to->deliver_text(std::make_shared<const std::string>(proto::error_json(e, id)));
  });
}

void Room::broadcast_state(const Peer* sender, const proto::ClientId& id) {
  update_info();
  auto plain = std::make_shared<const std::string>(proto::state_json(clock_.state()));
  std::shared_ptr<const std::string> reply;
  if (sender) reply = std::make_shared<const std::string>(proto::state_json(clock_.state(), id));
  for (auto& m : members_)
    if (auto p = m.peer.lock()) p->deliver_text(p.get() == sender ? reply : plain);
}

void Room::close(std::uint16_t code, std::string reason) {
  net::post(strand_, [self = shared_from_this(), code, reason = std::move(reason)] {
    if (self->closed_) return;
    self->closed_ = true;
    self->timer_.cancel();
    for (auto& m : self->members_)
      if (auto p = m.peer.lock()) p->close_from_room(code, reason);
    self->members_.clear();
    self->update_info();
  });
}

void Room::update_info() {
  std::lock_guard lock(info_mu_);
  info_clients_ = members_.size();
  info_aloud_ = clock_.state().music_aloud;
}

RoomInfo Room::info() const {
  std::lock_guard lock(info_mu_);
  return RoomInfo{id_,        score_,    tick_rate_,  info_clients_,
                  created_us_, capacity_, info_aloud_, avatar_};
}

}  // namespace server::rooms
