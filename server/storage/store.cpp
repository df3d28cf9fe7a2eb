#include "server/storage/store.hpp"

#include <sqlite3.h>

#include <chrono>

namespace server::storage {

namespace {

[[noreturn]] void fail(sqlite3* db, int rc, const std::string& what) {
  const int primary = rc & 0xff;
  const std::string msg = what + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
  if (primary == SQLITE_FULL) throw StoreError(StoreError::Kind::full, msg);
  throw StoreError(StoreError::Kind::unavailable, msg);
}

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A prepared statement, finalized on scope exit.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    const int rc = sqlite3_prepare_v2(db, sql, -1, &s_, nullptr);
    if (rc != SQLITE_OK) fail(db, rc, "prepare");
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& bind(int i, std::int64_t v) {
    check(sqlite3_bind_int64(s_, i, v));
    return *this;
  }
  // true: a row is available
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail(db_, rc, "step");
  }
  std::int64_t integer(int col) { return sqlite3_column_int64(s_, col); }
  std::string text(int col) {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s_, col));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, col))) : "";
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail(db_, rc, "bind");
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

void exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = err ? err : "";
    sqlite3_free(err);
    fail(db, rc, std::string("exec: ") + msg);
  }
}

// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() ran.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { exec(db, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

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
)sql";

}  // namespace

std::unique_ptr<Store> Store::open(const std::filesystem::path& dir, StoreOptions o) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw StoreError(StoreError::Kind::unavailable,
                     "cannot create " + dir.string() + ": " + ec.message());
  const std::string path = (dir / "arabesque.db").string();
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = "cannot open " + path + ": " + sqlite3_errstr(rc);
    sqlite3_close(db);
    throw StoreError(StoreError::Kind::unavailable, msg);
  }
  std::unique_ptr<Store> s(new Store(db));
  sqlite3_busy_timeout(db, 2000);
  exec(db, "PRAGMA journal_mode=WAL");
  exec(db, "PRAGMA synchronous=FULL");
  exec(db, "PRAGMA foreign_keys=ON");
  exec(db, kSchema);
  if (o.max_bytes) {
    Stmt ps(db, "PRAGMA page_size");
    ps.step();
    const std::int64_t page = ps.integer(0);
    const std::string sql =
        "PRAGMA max_page_count=" + std::to_string(std::max<std::uint64_t>(o.max_bytes / page, 8));
    Stmt mp(db, sql.c_str());
    mp.step();
  }
  return s;
}

Store::Store(sqlite3* db) : db_(db) {}
Store::~Store() { sqlite3_close(db_); }

Revision Store::create(const std::string& id, const std::string& title, const std::string& summary,
                       const std::string& text) {
  std::lock_guard lock(mu_);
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
  return Revision{id, 1, 1, now, title, summary, text};
}

std::optional<Revision> Store::add_revision(const std::string& id, const std::string& title,
                                            const std::string& summary, const std::string& text) {
  std::lock_guard lock(mu_);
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
  return Revision{id, rev, rev, now, title, summary, text};
}

std::optional<Revision> Store::get(const std::string& id, std::optional<int> revision) {
  std::lock_guard lock(mu_);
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
}

std::vector<Revision> Store::list() {
  std::lock_guard lock(mu_);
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
}

bool Store::remove(const std::string& id) {
  std::lock_guard lock(mu_);
  Transaction t(db_);
  Stmt(db_, "DELETE FROM revisions WHERE score_id = ?1").bind(1, id).step();
  Stmt d(db_, "DELETE FROM scores WHERE id = ?1");
  d.bind(1, id).step();
  const bool existed = sqlite3_changes(db_) > 0;
  t.commit();
  return existed;
}

bool Store::healthy() {
  try {
    std::lock_guard lock(mu_);
    Stmt q(db_, "SELECT 1");
    return q.step();
  } catch (const StoreError&) {
    return false;
  }
}

}  // namespace server::storage
