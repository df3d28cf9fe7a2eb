#include "server/storage/sqlite_store.hpp"
#include "server/storage/sqlite_common.hpp"

#include <sqlite3.h>

#include <chrono>
#include <fstream>
#include <iostream>

namespace server::storage {

using namespace sqlite;

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS scores (
  id TEXT PRIMARY KEY,
  created_us INTEGER NOT NULL,
  latest INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS revisions (
  score_id TEXT NOT NULL REFERENCES scores(id) ON DELETE CASCADE,
  revision INTEGER NOT NULL,
  created_us INTEGER NOT NULL,
  title TEXT NOT NULL,
  summary TEXT NOT NULL,
  text TEXT NOT NULL,
  PRIMARY KEY (score_id, revision)
);
CREATE TABLE IF NOT EXISTS music (
  score_id TEXT PRIMARY KEY REFERENCES scores(id) ON DELETE CASCADE,
  content_type TEXT NOT NULL,
  size INTEGER NOT NULL,
  sha256 TEXT NOT NULL,
  created_us INTEGER NOT NULL,
  bytes BLOB NOT NULL
);
CREATE TABLE IF NOT EXISTS avatars (
  id TEXT PRIMARY KEY,
  name TEXT NOT NULL,
  summary TEXT NOT NULL,
  size INTEGER NOT NULL,
  sha256 TEXT NOT NULL,
  created_us INTEGER NOT NULL,
  bytes BLOB NOT NULL
);
)sql";

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

// The WAL header (https://www.sqlite.org/fileformat2.html#walformat, 32 bytes): the magic
// 0x377f0682/3, format version 3007000, and the checksum of its first 24 bytes. Empty when it is
// sound (or the file is absent or empty), else what is wrong.
std::string wal_header_problem(const std::string& wal_path) {
  std::ifstream in(wal_path, std::ios::binary);
  if (!in) return {};
  unsigned char h[32] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const auto got = in.gcount();
  if (got == 0) return {};
  if (got < 32) return "its header is cut short";
  const std::uint32_t magic = be32(h);
  if (magic != 0x377f0682u && magic != 0x377f0683u) return "its header has no WAL magic number";
  if (be32(h + 4) != 3007000u) return "its header names an unknown format version";
  // the checksum runs over 32-bit words, big-endian for magic ...683, little-endian for ...682
  const bool big = magic & 1u;
  std::uint32_t s0 = 0, s1 = 0;
  for (int i = 0; i < 24; i += 8) {
    auto word = [&](int at) {
      const unsigned char* p = h + at;
      return big ? be32(p)
                 : (std::uint32_t{p[3]} << 24) | (std::uint32_t{p[2]} << 16) |
                       (std::uint32_t{p[1]} << 8) | std::uint32_t{p[0]};
    };
    s0 += word(i) + s1;
    s1 += word(i + 4) + s0;
  }
  if (s0 != be32(h + 24) || s1 != be32(h + 28)) return "its header checksum does not match";
  return {};
}

}  // namespace

template <class F>
auto SqliteStore::guarded(F&& f) {
  std::lock_guard lock(mu_);
  if (corrupt_)
    throw StoreError(StoreError::Kind::corrupt, path_ + " is corrupt; restart the service after "
                                                "restoring it");
  try {
    return f();
  } catch (const StoreError& e) {
    if (e.kind() == StoreError::Kind::corrupt) {
      if (!corrupt_.exchange(true))
        std::cerr << "arabesque serve: the database " << path_ << " is corrupt: " << e.what()
                  << "; every request that needs it answers 503" << std::endl;
    }
    throw;
  }
}

void SqliteStore::locked(const std::function<void()>& f) {
  guarded([&] { f(); });
}

bool SqliteStore::remove_rows(const char* sql, const std::string& key) {
  bool removed = false;
  guarded([&] {
    Transaction t(db_);
    Stmt d(db_, sql);
    d.bind(1, key);
    d.step();
    removed = sqlite3_changes(db_) > 0;
    t.commit();
    after_write();
  });
  return removed;
}

void SqliteStore::after_write() {
  if (!quota_) return;
  // keep the WAL within the quota's share: copy it into the database and truncate it (a
  // reader holding an old snapshot may make this partial; the next write retries)
  sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
}

std::unique_ptr<SqliteStore> SqliteStore::open(const std::filesystem::path& dir, StoreOptions o) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw StoreError(StoreError::Kind::unavailable,
                     "cannot create " + dir.string() + ": " + ec.message());
  const std::string path = (dir / "arabesque.db").string();
  const auto refuse = [&](const std::string& why) {
    throw StoreError(StoreError::Kind::corrupt,
                     path + " " + why + ". Nothing was changed; keep a copy of the folder, then "
                     "restore the file from a backup (or move it away to start with an empty store)");
  };
  if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) == 0 && !ec)
    refuse("is empty (0 bytes) although it exists: it was truncated");
  if (const std::string wal = wal_header_problem(path + "-wal"); !wal.empty())
    refuse("has a damaged write-ahead log (" + path + "-wal: " + wal +
           "); SQLite would drop the commits in it");
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = "cannot open " + path + ": " + sqlite3_errstr(rc);
    sqlite3_close(db);
    throw StoreError(StoreError::Kind::unavailable, msg);
  }
  std::unique_ptr<SqliteStore> s(new SqliteStore(db, path, o.max_bytes != 0));
  sqlite3_busy_timeout(db, 2000);
  try {
    Stmt check(db, "PRAGMA quick_check");
    std::string verdict;
    while (check.step()) {
      if (!verdict.empty()) verdict += "; ";
      if (verdict.size() < 300) verdict += check.text(0);
    }
    if (verdict != "ok") refuse("fails its integrity check (quick_check: " + verdict + ")");
  } catch (const StoreError& e) {
    if (e.kind() == StoreError::Kind::corrupt && std::string(e.what()).find(path) == 0) throw;
    refuse(std::string("fails its integrity check (") + e.what() + ")");
  }
  exec(db, "PRAGMA journal_mode=WAL");
  exec(db, "PRAGMA synchronous=FULL");
  exec(db, "PRAGMA foreign_keys=ON");
  exec(db, kSchema);
  if (o.max_bytes) {
    Stmt ps(db, "PRAGMA page_size");
    ps.step();
    const std::int64_t page = ps.integer(0);
    const auto pages = static_cast<std::uint64_t>(static_cast<double>(o.max_bytes) *
                                                  kQuotaDatabaseShare / static_cast<double>(page));
    const std::string sql = "PRAGMA max_page_count=" + std::to_string(std::max<std::uint64_t>(pages, 8));
    Stmt mp(db, sql.c_str());
    mp.step();
  }
  return s;
}

SqliteStore::SqliteStore(sqlite3* db, std::string path, bool quota)
    : db_(db), path_(std::move(path)), quota_(quota) {}
SqliteStore::~SqliteStore() { sqlite3_close(db_); }

Revision SqliteStore::create(const std::string& id, const std::string& title, const std::string& summary,
                       const std::string& text) {
  return guarded([&] {
  Transaction t(db_);
  const std::int64_t now = now_us();
  Stmt(db_, "INSERT INTO scores(id, created_us, latest) VALUES(?1, ?2, 1)")
      .bind(1, id)
      .bind(2, now)
      .step();
  Stmt(db_,
       "INSERT INTO revisions(score_id, revision, created_us, title, summary, text) "
       "VALUES(?1, 1, ?2, ?3, ?4, ?5)")
      .bind(1, id)
      .bind(2, now)
      .bind(3, title)
      .bind(4, summary)
      .bind(5, text)
      .step();
  t.commit();
  after_write();
  return Revision{id, 1, 1, now, title, summary, text};
  });
}

std::optional<Revision> SqliteStore::add_revision(const std::string& id, const std::string& title,
                                            const std::string& summary, const std::string& text) {
  return guarded([&]() -> std::optional<Revision> {
  Transaction t(db_);
  Stmt q(db_, "SELECT latest FROM scores WHERE id = ?1");
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  const int rev = static_cast<int>(q.integer(0)) + 1;
  const std::int64_t now = now_us();
  Stmt(db_, "UPDATE scores SET latest = ?2 WHERE id = ?1")
      .bind(1, id)
      .bind(2, std::int64_t{rev})
      .step();
  Stmt(db_,
       "INSERT INTO revisions(score_id, revision, created_us, title, summary, text) "
       "VALUES(?1, ?2, ?3, ?4, ?5, ?6)")
      .bind(1, id)
      .bind(2, std::int64_t{rev})
      .bind(3, now)
      .bind(4, title)
      .bind(5, summary)
      .bind(6, text)
      .step();
  t.commit();
  after_write();
  return Revision{id, rev, rev, now, title, summary, text};
  });
}

std::optional<Revision> SqliteStore::get(const std::string& id, std::optional<int> revision) {
  return guarded([&]() -> std::optional<Revision> {
  Stmt q(db_,
         "SELECT r.revision, s.latest, r.created_us, r.title, r.summary, r.text "
         "FROM scores s JOIN revisions r ON r.score_id = s.id "
         "WHERE s.id = ?1 AND r.revision = COALESCE(?2, s.latest)");
  q.bind(1, id);
  if (revision) q.bind(2, std::int64_t{*revision});
  if (!q.step()) return std::nullopt;
  return Revision{id,
                  static_cast<int>(q.integer(0)),
                  static_cast<int>(q.integer(1)),
                  q.integer(2),
                  q.text(3),
                  q.text(4),
                  q.text(5)};
  });
}

std::vector<Revision> SqliteStore::list() {
  return guarded([&] {
  Stmt q(db_,
         "SELECT s.id, r.revision, r.created_us, r.title, r.summary "
         "FROM scores s JOIN revisions r ON r.score_id = s.id AND r.revision = s.latest "
         "ORDER BY s.created_us, s.id");
  std::vector<Revision> out;
  while (q.step()) {
    Revision r;
    r.id = q.text(0);
    r.revision = r.latest = static_cast<int>(q.integer(1));
    r.created_us = q.integer(2);
    r.title = q.text(3);
    r.summary = q.text(4);
    out.push_back(std::move(r));
  }
  return out;
  });
}

bool SqliteStore::remove(const std::string& id) {
  return guarded([&] {
  Transaction t(db_);
  Stmt(db_, "DELETE FROM revisions WHERE score_id = ?1").bind(1, id).step();
  Stmt d(db_, "DELETE FROM scores WHERE id = ?1");
  d.bind(1, id).step();
  const bool existed = sqlite3_changes(db_) > 0;
  t.commit();
  after_write();
  return existed;
  });
}

std::vector<std::pair<std::string, std::uint64_t>> SqliteStore::local_files() const {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const auto& [file, suffix] : {std::pair{"database", ""}, std::pair{"wal", "-wal"},
                                     std::pair{"shm", "-shm"}}) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path_ + suffix, ec);
    out.emplace_back(file, ec ? 0 : size);
  }
  return out;
}

bool SqliteStore::healthy() {
  if (corrupt_) return false;
  std::unique_lock lock(mu_, std::try_to_lock);
  if (!lock.owns_lock()) return true;  // a call is in progress: the database answers
  try {
    Stmt q(db_, "SELECT 1");
    return q.step();
  } catch (const StoreError&) {
    return false;
  }
}

}  // namespace server::storage
