#include "server/storage/pg_store.hpp"

#include "server/storage/pg_common.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace server::storage {

namespace {

using namespace pg;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The schema's migrations: kMigrations[v] takes version v to v + 1.
constexpr const char* kMigrations[] = {
    R"sql(
CREATE TABLE scores (
  id TEXT PRIMARY KEY,
  created_us BIGINT NOT NULL,
  latest INTEGER NOT NULL
);
CREATE TABLE revisions (
  score_id TEXT NOT NULL REFERENCES scores(id) ON DELETE CASCADE,
  revision INTEGER NOT NULL,
  created_us BIGINT NOT NULL,
  title TEXT NOT NULL,
  summary TEXT NOT NULL,
  text TEXT NOT NULL,
  PRIMARY KEY (score_id, revision)
);
)sql",
    // rooms shared by the instances (server/rooms/shared.hpp); state: JSON text
    R"sql(
CREATE TABLE rooms (
  id TEXT PRIMARY KEY,
  score_id TEXT NOT NULL,
  revision INTEGER NOT NULL,
  title TEXT NOT NULL,
  tick_rate DOUBLE PRECISION NOT NULL,
  created_us BIGINT NOT NULL,
  seq BIGINT NOT NULL,
  state TEXT NOT NULL
);
CREATE INDEX rooms_score ON rooms(score_id);
)sql",
    // presence: which instance holds sockets of which room (a heartbeat row); a room's last
    // moment with a socket anywhere, for its expiry
    R"sql(
ALTER TABLE rooms ADD COLUMN active_us BIGINT NOT NULL DEFAULT 0;
UPDATE rooms SET active_us = created_us;
CREATE TABLE presence (
  instance TEXT NOT NULL,
  room_id TEXT NOT NULL,
  sockets INTEGER NOT NULL,
  seen_us BIGINT NOT NULL,
  PRIMARY KEY (instance, room_id)
);
)sql",
    // music: one recording per score, stored out of line and uncompressed (STORAGE EXTERNAL) so
    // that a range read fetches only the chunks it needs
    R"sql(
CREATE TABLE music (
  score_id TEXT PRIMARY KEY REFERENCES scores(id) ON DELETE CASCADE,
  content_type TEXT NOT NULL,
  size BIGINT NOT NULL,
  sha256 TEXT NOT NULL,
  created_us BIGINT NOT NULL,
  bytes BYTEA NOT NULL
);
ALTER TABLE music ALTER COLUMN bytes SET STORAGE EXTERNAL;
)sql",
    // avatars (humanoid rigs as GLB), and the avatar a room's dancers are solved on ('': the
    // service's)
    R"sql(
CREATE TABLE avatars (
  id TEXT PRIMARY KEY,
  name TEXT NOT NULL,
  summary TEXT NOT NULL,
  size BIGINT NOT NULL,
  sha256 TEXT NOT NULL,
  created_us BIGINT NOT NULL,
  bytes BYTEA NOT NULL
);
ALTER TABLE rooms ADD COLUMN avatar TEXT NOT NULL DEFAULT '';
)sql",
};
static_assert(std::size(kMigrations) == kPgSchemaVersion);

constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(6172946118502)";

}  // namespace

std::string PgStore::redact(const std::string& uri) {
  std::string out = uri;
  // postgresql://user:password@host/...: the password sits between the user's ":" and the "@"
  if (const auto scheme = out.find("://"); scheme != std::string::npos) {
    const auto at = out.find('@', scheme + 3);
    const auto colon = out.find(':', scheme + 3);
    if (at != std::string::npos && colon < at) out.replace(colon + 1, at - colon - 1, "***");
  }
  // ... or in the query string
  if (const auto pw = out.find("password="); pw != std::string::npos) {
    const auto end = out.find('&', pw);
    out.replace(pw + 9, (end == std::string::npos ? out.size() : end) - pw - 9, "***");
  }
  return out;
}

PgStore::PgStore(std::string uri) : uri_(std::move(uri)), where_(redact(uri_)), db_(uri_, where_) {}

PgStore::~PgStore() {
  {
    std::lock_guard lock(stop_mu_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  if (monitor_.joinable()) monitor_.join();
}

void PgStore::monitor() {
  std::unique_lock stop(stop_mu_);
  while (!stop_cv_.wait_for(stop, std::chrono::milliseconds(kPgPingMs), [&] { return stopping_; }))
    db_.ping();
}

std::unique_ptr<PgStore> PgStore::open(const std::string& uri) {
  std::unique_ptr<PgStore> s(new PgStore(uri));
  s->db_.guarded([&](PGconn* c) {
    Transaction t(c);
    run(c, kMigrationLock);
    run(c, "CREATE TABLE IF NOT EXISTS arabesque_schema (version INTEGER NOT NULL)");
    const Result v = run(c, "SELECT version FROM arabesque_schema");
    int version = 0;
    if (PQntuples(v.get()) == 0)
      run(c, "INSERT INTO arabesque_schema(version) VALUES (0)");
    else
      version = static_cast<int>(integer(v, 0, 0));
    if (version > kPgSchemaVersion)
      throw StoreError(StoreError::Kind::unavailable,
                       s->where_ + " holds schema version " + std::to_string(version) +
                           ", newer than this program's " + std::to_string(kPgSchemaVersion) +
                           "; run the newer arabesque (nothing was changed)");
    for (; version < kPgSchemaVersion; ++version) {
      Result r(PQexec(c, kMigrations[version]), &PQclear);
      if (!r || PQresultStatus(r.get()) != PGRES_COMMAND_OK)
        fail(c, r.get(), "migration to schema version " + std::to_string(version + 1), false);
    }
    const std::string n = std::to_string(kPgSchemaVersion);
    run(c, "UPDATE arabesque_schema SET version = $1::integer", {&n});
    t.commit();
    return 0;
  });
  s->monitor_ = std::thread([p = s.get()] { p->monitor(); });
  return s;
}

Revision PgStore::create(const std::string& id, const std::string& title,
                         const std::string& summary, const std::string& text) {
  return db_.guarded([&](PGconn* c) {
    Transaction t(c);
    const std::int64_t now = now_us();
    const std::string at = std::to_string(now);
    run(c, "INSERT INTO scores(id, created_us, latest) VALUES($1, $2::bigint, 1)", {&id, &at});
    run(c,
        "INSERT INTO revisions(score_id, revision, created_us, title, summary, text) "
        "VALUES($1, 1, $2::bigint, $3, $4, $5)",
        {&id, &at, &title, &summary, &text});
    t.commit();
    return Revision{id, 1, 1, now, title, summary, text};
  });
}

std::optional<Revision> PgStore::add_revision(const std::string& id, const std::string& title,
                                              const std::string& summary, const std::string& text) {
  return db_.guarded([&](PGconn* c) -> std::optional<Revision> {
    Transaction t(c);
    // the row lock orders two instances revising the same score
    const Result q = run(c, "SELECT latest FROM scores WHERE id = $1 FOR UPDATE", {&id});
    if (PQntuples(q.get()) == 0) return std::nullopt;
    const int rev = static_cast<int>(integer(q, 0, 0)) + 1;
    const std::int64_t now = now_us();
    const std::string r = std::to_string(rev), at = std::to_string(now);
    run(c, "UPDATE scores SET latest = $2::integer WHERE id = $1", {&id, &r});
    run(c,
        "INSERT INTO revisions(score_id, revision, created_us, title, summary, text) "
        "VALUES($1, $2::integer, $3::bigint, $4, $5, $6)",
        {&id, &r, &at, &title, &summary, &text});
    t.commit();
    return Revision{id, rev, rev, now, title, summary, text};
  });
}

std::optional<Revision> PgStore::get(const std::string& id, std::optional<int> revision) {
  return db_.guarded([&](PGconn* c) -> std::optional<Revision> {
    const std::string r = revision ? std::to_string(*revision) : std::string();
    const Result q = run(c,
                         "SELECT r.revision, s.latest, r.created_us, r.title, r.summary, r.text "
                         "FROM scores s JOIN revisions r ON r.score_id = s.id "
                         "WHERE s.id = $1 AND r.revision = COALESCE($2::integer, s.latest)",
                         {&id, revision ? &r : nullptr});
    if (PQntuples(q.get()) == 0) return std::nullopt;
    return Revision{id,
                    static_cast<int>(integer(q, 0, 0)),
                    static_cast<int>(integer(q, 0, 1)),
                    integer(q, 0, 2),
                    text(q, 0, 3),
                    text(q, 0, 4),
                    text(q, 0, 5)};
  });
}

std::vector<Revision> PgStore::list() {
  return db_.guarded([&](PGconn* c) {
    const Result q =
        run(c,
            "SELECT s.id, r.revision, r.created_us, r.title, r.summary "
            "FROM scores s JOIN revisions r ON r.score_id = s.id AND r.revision = s.latest "
            "ORDER BY s.created_us, s.id");
    std::vector<Revision> out;
    for (int i = 0, n = PQntuples(q.get()); i < n; ++i) {
      Revision r;
      r.id = text(q, i, 0);
      r.revision = r.latest = static_cast<int>(integer(q, i, 1));
      r.created_us = integer(q, i, 2);
      r.title = text(q, i, 3);
      r.summary = text(q, i, 4);
      out.push_back(std::move(r));
    }
    return out;
  });
}

bool PgStore::remove(const std::string& id) {
  return db_.guarded([&](PGconn* c) {
    Transaction t(c);
    run(c, "DELETE FROM revisions WHERE score_id = $1", {&id});
    const Result d = run(c, "DELETE FROM scores WHERE id = $1", {&id});
    const bool existed = std::strcmp(PQcmdTuples(d.get()), "0") != 0;
    t.commit();
    return existed;
  });
}

bool PgStore::put_music(const std::string& id, const std::string& content_type,
                        std::string_view bytes, const std::string& sha256_hex) {
  return db_.guarded([&](PGconn* c) {
    Transaction t(c);
    // the score's row lock orders the upload against the score's deletion
    const Result q = run(c, "SELECT 1 FROM scores WHERE id = $1 FOR UPDATE", {&id});
    if (PQntuples(q.get()) == 0) return false;
    const std::string size = std::to_string(bytes.size()), at = std::to_string(now_us());
    // the recording as one binary parameter (no text escaping of up to 64 MiB)
    const char* values[] = {id.c_str(), content_type.c_str(), size.c_str(), sha256_hex.c_str(),
                            at.c_str(), bytes.data()};
    const int lengths[] = {0, 0, 0, 0, 0, static_cast<int>(bytes.size())};
    const int formats[] = {0, 0, 0, 0, 0, 1};
    const char* sql =
        "INSERT INTO music(score_id, content_type, size, sha256, created_us, bytes) "
        "VALUES($1, $2, $3::bigint, $4, $5::bigint, $6::bytea) "
        "ON CONFLICT (score_id) DO UPDATE SET content_type = EXCLUDED.content_type, "
        "size = EXCLUDED.size, sha256 = EXCLUDED.sha256, created_us = EXCLUDED.created_us, "
        "bytes = EXCLUDED.bytes";
    Result r(PQexecParams(c, sql, 6, nullptr, values, lengths, formats, 0), &PQclear);
    if (!r || PQresultStatus(r.get()) != PGRES_COMMAND_OK) fail(c, r.get(), "storing music", false);
    t.commit();
    return true;
  });
}

std::optional<MusicMeta> PgStore::music_meta(const std::string& id) {
  return db_.guarded([&](PGconn* c) -> std::optional<MusicMeta> {
    const Result q =
        run(c, "SELECT content_type, size, sha256, created_us FROM music WHERE score_id = $1",
            {&id});
    if (PQntuples(q.get()) == 0) return std::nullopt;
    return MusicMeta{text(q, 0, 0), static_cast<std::uint64_t>(integer(q, 0, 1)), text(q, 0, 2),
                     integer(q, 0, 3)};
  });
}

namespace {

// The first row's first column of `sql` run with binary results (a BYTEA as its bytes); nullopt
// when it selects no row. `what` names the read in the error of a failed query.
std::optional<std::string> binary_cell(PGconn* c, const char* sql, int n, const char* const* values,
                                       const char* what) {
  Result r(PQexecParams(c, sql, n, nullptr, values, nullptr, nullptr, 1), &PQclear);
  if (!r || PQresultStatus(r.get()) != PGRES_TUPLES_OK) fail(c, r.get(), what, false);
  if (PQntuples(r.get()) == 0) return std::nullopt;
  return std::string(PQgetvalue(r.get(), 0, 0), static_cast<std::size_t>(PQgetlength(r.get(), 0, 0)));
}

}  // namespace

std::optional<std::string> PgStore::read_music(const std::string& id, std::uint64_t offset,
                                               std::uint64_t length) {
  return db_.guarded([&](PGconn* c) -> std::optional<std::string> {
    // substring() counts from 1; a slice of an EXTERNAL value reads only its chunks
    const std::string from = std::to_string(offset + 1);
    const std::string count = std::to_string(std::min<std::uint64_t>(length, 1u << 30));
    const char* values[] = {id.c_str(), from.c_str(), count.c_str()};
    return binary_cell(
        c, "SELECT substring(bytes FROM $2::integer FOR $3::integer) FROM music WHERE score_id = $1",
        3, values, "reading music");
  });
}

bool PgStore::remove_music(const std::string& id) {
  return db_.guarded([&](PGconn* c) {
    const Result d = run(c, "DELETE FROM music WHERE score_id = $1", {&id});
    return std::strcmp(PQcmdTuples(d.get()), "0") != 0;
  });
}

namespace {

constexpr const char* kAvatarColumns = "id, name, summary, size, sha256, created_us";

AvatarMeta avatar_at(const Result& r, int i) {
  return AvatarMeta{text(r, i, 0), text(r, i, 1), text(r, i, 2),
                    static_cast<std::uint64_t>(integer(r, i, 3)), text(r, i, 4), integer(r, i, 5)};
}

}  // namespace

AvatarMeta PgStore::create_avatar(const AvatarMeta& meta, std::string_view glb) {
  return db_.guarded([&](PGconn* c) {
    AvatarMeta out = meta;
    out.size = glb.size();
    out.created_us = now_us();
    const std::string size = std::to_string(out.size), at = std::to_string(out.created_us);
    // the GLB as one binary parameter (no text escaping)
    const char* values[] = {out.id.c_str(),     out.name.c_str(), out.summary.c_str(), size.c_str(),
                            out.sha256.c_str(), at.c_str(),       glb.data()};
    const int lengths[] = {0, 0, 0, 0, 0, 0, static_cast<int>(glb.size())};
    const int formats[] = {0, 0, 0, 0, 0, 0, 1};
    const char* sql =
        "INSERT INTO avatars(id, name, summary, size, sha256, created_us, bytes) "
        "VALUES($1, $2, $3, $4::bigint, $5, $6::bigint, $7::bytea)";
    Result r(PQexecParams(c, sql, 7, nullptr, values, lengths, formats, 0), &PQclear);
    if (!r || PQresultStatus(r.get()) != PGRES_COMMAND_OK)
      fail(c, r.get(), "storing an avatar", true);
    return out;
  });
}

std::vector<AvatarMeta> PgStore::list_avatars() {
  return db_.guarded([&](PGconn* c) {
    const std::string sql =
        std::string("SELECT ") + kAvatarColumns + " FROM avatars ORDER BY created_us, id";
    const Result r = run(c, sql.c_str());
    std::vector<AvatarMeta> out;
    for (int i = 0, n = PQntuples(r.get()); i < n; ++i) out.push_back(avatar_at(r, i));
    return out;
  });
}

std::optional<AvatarMeta> PgStore::avatar_meta(const std::string& id) {
  return db_.guarded([&](PGconn* c) -> std::optional<AvatarMeta> {
    const std::string sql = std::string("SELECT ") + kAvatarColumns + " FROM avatars WHERE id = $1";
    const Result r = run(c, sql.c_str(), {&id});
    if (PQntuples(r.get()) == 0) return std::nullopt;
    return avatar_at(r, 0);
  });
}

std::optional<std::string> PgStore::read_avatar(const std::string& id) {
  return db_.guarded([&](PGconn* c) -> std::optional<std::string> {
    const char* values[] = {id.c_str()};
    return binary_cell(c, "SELECT bytes FROM avatars WHERE id = $1", 1, values, "reading an avatar");
  });
}

bool PgStore::remove_avatar(const std::string& id) {
  return db_.guarded([&](PGconn* c) {
    const Result d = run(c, "DELETE FROM avatars WHERE id = $1", {&id});
    return std::strcmp(PQcmdTuples(d.get()), "0") != 0;
  });
}

bool PgStore::import_score(const std::vector<Revision>& revisions) {
  if (revisions.empty()) return false;
  return db_.guarded([&](PGconn* c) {
    Transaction t(c);
    const std::string& id = revisions.front().id;
    const Result q = run(c, "SELECT 1 FROM scores WHERE id = $1", {&id});
    if (PQntuples(q.get()) > 0) return false;
    const std::string created = std::to_string(revisions.front().created_us);
    const std::string latest = std::to_string(revisions.back().revision);
    run(c, "INSERT INTO scores(id, created_us, latest) VALUES($1, $2::bigint, $3::integer)",
        {&id, &created, &latest});
    for (const auto& r : revisions) {
      const std::string rev = std::to_string(r.revision), at = std::to_string(r.created_us);
      run(c,
          "INSERT INTO revisions(score_id, revision, created_us, title, summary, text) "
          "VALUES($1, $2::integer, $3::bigint, $4, $5, $6)",
          {&id, &rev, &at, &r.title, &r.summary, &r.text});
    }
    t.commit();
    return true;
  });
}

bool PgStore::healthy() { return db_.healthy; }

}  // namespace server::storage
