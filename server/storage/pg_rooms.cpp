#include "server/storage/pg_rooms.hpp"

#include <poll.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <random>
#include <sstream>

#include "server/storage/pg_store.hpp"

namespace server::storage {

using namespace pg;

namespace {

constexpr const char* kColumns =
    "id, score_id, revision, title, tick_rate, created_us, state, avatar";

rooms::RoomRow row_at(const Result& r, int i) {
  rooms::RoomRow row;
  row.id = text(r, i, 0);
  row.score.id = text(r, i, 1);
  row.score.revision = static_cast<int>(integer(r, i, 2));
  row.score.title = text(r, i, 3);
  row.tick_rate = std::stod(text(r, i, 4));
  row.created_us = integer(r, i, 5);
  row.avatar = text(r, i, 7);
  try {
    row.state = rooms::state_from_json(text(r, i, 6));
  } catch (const std::runtime_error& e) {
    throw StoreError(StoreError::Kind::corrupt, "room " + row.id + ": " + e.what());
  }
  return row;
}

std::string random_tag() {
  std::random_device rd;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%08x%08x", rd(), rd());
  return buf;
}

}  // namespace

PgRooms::PgRooms(const std::string& uri)
    : uri_(uri), instance_(random_tag()), db_(uri, PgStore::redact(uri)) {}

void PgRooms::announce(PGconn* c, const std::string& id, const std::string& what) {
  const std::string payload = id + " " + instance_ + " " + what;
  run(c, "SELECT pg_notify('arabesque_rooms', $1)", {&payload});
}

PgRooms::~PgRooms() { stop_listening(); }

void PgRooms::stop_listening() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void PgRooms::create(const rooms::RoomRow& row) {
  db_.guarded([&](PGconn* c) {
    const std::string rev = std::to_string(row.score.revision);
    std::ostringstream tick_text;
    tick_text.precision(17);
    tick_text << row.tick_rate;
    const std::string tick = tick_text.str();
    const std::string created = std::to_string(row.created_us);
    const std::string seq = std::to_string(row.state.seq);
    const std::string state = rooms::state_to_json(row.state);
    run(c,
        "INSERT INTO rooms(id, score_id, revision, title, tick_rate, created_us, seq, state, "
        "active_us, avatar) "
        "VALUES($1, $2, $3::integer, $4, $5::double precision, $6::bigint, $7::bigint, $8, "
        "$6::bigint, $9)",
        {&row.id, &row.score.id, &rev, &row.score.title, &tick, &created, &seq, &state,
         &row.avatar});
    return 0;
  });
}

std::optional<rooms::RoomRow> PgRooms::get(const std::string& id) {
  return db_.guarded([&](PGconn* c) -> std::optional<rooms::RoomRow> {
    const std::string sql = std::string("SELECT ") + kColumns + " FROM rooms WHERE id = $1";
    const Result r = run(c, sql.c_str(), {&id});
    if (PQntuples(r.get()) == 0) return std::nullopt;
    return row_at(r, 0);
  });
}

std::vector<rooms::RoomRow> PgRooms::list() {
  return db_.guarded([&](PGconn* c) {
    const std::string sql =
        std::string("SELECT ") + kColumns + " FROM rooms ORDER BY created_us, id";
    const Result r = run(c, sql.c_str());
    std::vector<rooms::RoomRow> out;
    for (int i = 0, n = PQntuples(r.get()); i < n; ++i) out.push_back(row_at(r, i));
    return out;
  });
}

bool PgRooms::remove(const std::string& id) {
  return db_.guarded([&](PGconn* c) {
    Transaction t(c);
    const Result d = run(c, "DELETE FROM rooms WHERE id = $1", {&id});
    const bool existed = std::strcmp(PQcmdTuples(d.get()), "0") != 0;
    if (existed) announce(c, id, "deleted");
    t.commit();
    return existed;
  });
}

void PgRooms::remove_score(const std::string& score_id) {
  db_.guarded([&](PGconn* c) {
    Transaction t(c);
    const Result d = run(c, "DELETE FROM rooms WHERE score_id = $1 RETURNING id", {&score_id});
    for (int i = 0, n = PQntuples(d.get()); i < n; ++i) announce(c, text(d, i, 0), "deleted");
    t.commit();
    return 0;
  });
}

std::optional<proto::RoomState> PgRooms::control(
    const std::string& id, const std::function<proto::RoomState(const proto::RoomState&)>& apply) {
  return db_.guarded([&](PGconn* c) -> std::optional<proto::RoomState> {
    Transaction t(c);
    const std::string sql =
        std::string("SELECT ") + kColumns + " FROM rooms WHERE id = $1 FOR UPDATE";
    const Result r = run(c, sql.c_str(), {&id});
    if (PQntuples(r.get()) == 0) return std::nullopt;
    const proto::RoomState old = row_at(r, 0).state;
    const proto::RoomState next = apply(old);
    if (next.seq == old.seq) return next;  // nothing to change (the transaction rolls back)
    const std::string seq = std::to_string(next.seq);
    const std::string state = rooms::state_to_json(next);
    run(c, "UPDATE rooms SET seq = $2::bigint, state = $3 WHERE id = $1", {&id, &seq, &state});
    announce(c, id, state);
    t.commit();
    return next;
  });
}

std::vector<std::string> PgRooms::heartbeat(
    const std::vector<std::pair<std::string, std::size_t>>& local, std::int64_t expiry_us) {
  return db_.guarded([&](PGconn* c) {
    const std::int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count();
    const std::string now_s = std::to_string(now);
    const std::string stale = std::to_string(now - rooms::kPresenceStaleUs);
    const std::string expired = std::to_string(now - expiry_us);
    Transaction t(c);
    run(c, "DELETE FROM presence WHERE instance = $1 OR seen_us < $2::bigint",
        {&instance_, &stale});
    for (const auto& [id, sockets] : local) {
      const std::string n = std::to_string(sockets);
      run(c,
          "INSERT INTO presence(instance, room_id, sockets, seen_us) "
          "VALUES($1, $2, $3::integer, $4::bigint)",
          {&instance_, &id, &n, &now_s});
      if (sockets > 0)
        run(c, "UPDATE rooms SET active_us = $2::bigint WHERE id = $1", {&id, &now_s});
    }
    // a room is active while any fresh presence row has sockets in it
    const Result ended =
        run(c,
            "DELETE FROM rooms r WHERE r.active_us < $1::bigint AND NOT EXISTS ("
            "SELECT 1 FROM presence p WHERE p.room_id = r.id AND p.sockets > 0) RETURNING r.id",
            {&expired});
    std::vector<std::string> out;
    for (int i = 0, n = PQntuples(ended.get()); i < n; ++i) {
      out.push_back(text(ended, i, 0));
      announce(c, out.back(), "deleted");
    }
    t.commit();
    return out;
  });
}

std::size_t PgRooms::sockets_elsewhere(const std::string& id) {
  return db_.guarded([&](PGconn* c) {
    const std::int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count();
    const std::string stale = std::to_string(now - rooms::kPresenceStaleUs);
    const Result r = run(c,
                         "SELECT COALESCE(SUM(sockets), 0) FROM presence "
                         "WHERE room_id = $1 AND instance <> $2 AND seen_us >= $3::bigint",
                         {&id, &instance_, &stale});
    return static_cast<std::size_t>(integer(r, 0, 0));
  });
}

void PgRooms::listen(Listener l) {
  listener_ = std::move(l);
  thread_ = std::thread([this] { listen_loop(); });
}

void PgRooms::listen_loop() {
  PGconn* c = nullptr;
  const std::string where = PgStore::redact(uri_);
  while (!stop_) {
    if (!c || PQstatus(c) != CONNECTION_OK) {
      if (c) PQfinish(c);
      c = nullptr;
      try {
        c = pg::connect(uri_, where);
        run(c, "LISTEN arabesque_rooms");
      } catch (const StoreError&) {
        if (c) PQfinish(c);
        c = nullptr;
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
        continue;
      }
      if (listener_.on_resync) listener_.on_resync();
    }
    pollfd p{PQsocket(c), POLLIN, 0};
    if (poll(&p, 1, 200) < 0) continue;
    if (!PQconsumeInput(c)) {
      PQfinish(c);
      c = nullptr;
      continue;
    }
    while (PGnotify* n = PQnotifies(c)) {
      const std::string payload = n->extra ? n->extra : "";
      PQfreemem(n);
      const auto sp = payload.find(' ');
      const auto sp2 = sp == std::string::npos ? sp : payload.find(' ', sp + 1);
      if (sp2 == std::string::npos) continue;
      // this instance's own changes reached its rooms with their commits
      if (payload.compare(sp + 1, sp2 - sp - 1, instance_) == 0) continue;
      const std::string id = payload.substr(0, sp), rest = payload.substr(sp2 + 1);
      try {
        if (rest == "deleted") {
          if (listener_.on_deleted) listener_.on_deleted(id);
        } else if (listener_.on_state) {
          listener_.on_state(id, rooms::state_from_json(rest));
        }
      } catch (const std::exception& e) {
        std::cerr << "arabesque serve: ignoring a room announcement: " << e.what() << std::endl;
      }
    }
  }
  if (c) PQfinish(c);
}

}  // namespace server::storage
