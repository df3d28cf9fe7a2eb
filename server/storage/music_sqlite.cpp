// The music block of Store (store.hpp) in SQLite: one row of the `music` table per score
// (schema in store.cpp; the row goes with its score by ON DELETE CASCADE), the recording in one
// BLOB column. Writes are one IMMEDIATE transaction committed with synchronous=FULL before the
// call returns; reads of a range use SQLite's incremental BLOB I/O (sqlite3_blob_read), which
// reads only the pages that hold the range.
#include <sqlite3.h>

#include <chrono>
#include <string>

#include "server/storage/sqlite_store.hpp"

namespace server::storage {

namespace {

// SQLite result codes to StoreError kinds, as for the scores: full (507), corrupt, unavailable.
void check(sqlite3* db, int rc, const char* what) {
  if (rc == SQLITE_OK || rc == SQLITE_DONE || rc == SQLITE_ROW) return;
  const int primary = rc & 0xff;
  const std::string msg = std::string("music ") + what + ": " + sqlite3_errmsg(db);
  if (primary == SQLITE_FULL) throw StoreError(StoreError::Kind::full, msg);
  if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB)
    throw StoreError(StoreError::Kind::corrupt, msg);
  throw StoreError(StoreError::Kind::unavailable, msg);
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    check(db, sqlite3_prepare_v2(db, sql, -1, &s_, nullptr), "prepare");
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() { return s_; }
  void text(int i, std::string_view v) {
    check(db_, sqlite3_bind_text64(s_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
          "bind");
  }
  // true: a row
  bool step() {
    const int rc = sqlite3_step(s_);
    check(db_, rc, "step");
    return rc == SQLITE_ROW;
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

class Immediate {
 public:
  explicit Immediate(sqlite3* db) : db_(db) {
    check(db, sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), "begin");
  }
  ~Immediate() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    check(db_, sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr), "commit");
    done_ = true;
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool SqliteStore::put_music(const std::string& id, const std::string& content_type,
                      std::string_view bytes, const std::string& sha256_hex) {
  bool stored = false;
  locked([&] {
    Immediate t(db_);
    Statement exists(db_, "SELECT 1 FROM scores WHERE id = ?1");
    exists.text(1, id);
    if (!exists.step()) return;
    Statement put(db_,
                  "INSERT INTO music(score_id, content_type, size, sha256, created_us, bytes) "
                  "VALUES(?1, ?2, ?3, ?4, ?5, ?6) "
                  "ON CONFLICT(score_id) DO UPDATE SET content_type = excluded.content_type, "
                  "size = excluded.size, sha256 = excluded.sha256, "
                  "created_us = excluded.created_us, bytes = excluded.bytes");
    put.text(1, id);
    put.text(2, content_type);
    check(db_, sqlite3_bind_int64(put.get(), 3, static_cast<sqlite3_int64>(bytes.size())), "bind");
    put.text(4, sha256_hex);
    check(db_, sqlite3_bind_int64(put.get(), 5, now_us()), "bind");
    check(db_, sqlite3_bind_blob64(put.get(), 6, bytes.data(), bytes.size(), SQLITE_STATIC),
          "bind");
    put.step();
    t.commit();
    after_write();
    stored = true;
  });
  return stored;
}

std::optional<MusicMeta> SqliteStore::music_meta(const std::string& id) {
  std::optional<MusicMeta> out;
  locked([&] {
    Statement q(db_, "SELECT content_type, size, sha256, created_us FROM music WHERE score_id = ?1");
    q.text(1, id);
    if (!q.step()) return;
    auto column = [&](int c) {
      const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(q.get(), c));
      return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(q.get(), c)))
               : std::string();
    };
    out = MusicMeta{column(0), static_cast<std::uint64_t>(sqlite3_column_int64(q.get(), 1)),
                    column(2), sqlite3_column_int64(q.get(), 3)};
  });
  return out;
}

std::optional<std::string> SqliteStore::read_music(const std::string& id, std::uint64_t offset,
                                             std::uint64_t length) {
  std::optional<std::string> out;
  locked([&] {
    // one read transaction, so that the row found is the row read
    check(db_, sqlite3_exec(db_, "BEGIN", nullptr, nullptr, nullptr), "begin");
    struct End {
      sqlite3* db;
      ~End() { sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr); }
    } end{db_};
    Statement q(db_, "SELECT rowid FROM music WHERE score_id = ?1");
    q.text(1, id);
    if (!q.step()) return;
    const sqlite3_int64 row = sqlite3_column_int64(q.get(), 0);
    sqlite3_blob* blob = nullptr;
    const int rc = sqlite3_blob_open(db_, "main", "music", "bytes", row, 0, &blob);
    struct Close {
      sqlite3_blob* b;
      ~Close() { sqlite3_blob_close(b); }
    } close{blob};
    check(db_, rc, "open");
    const auto size = static_cast<std::uint64_t>(sqlite3_blob_bytes(blob));
    const std::uint64_t from = std::min(offset, size);
    const std::uint64_t n = std::min(length, size - from);
    std::string bytes(n, '\0');
    if (n) check(db_, sqlite3_blob_read(blob, bytes.data(), static_cast<int>(n),
                                        static_cast<int>(from)),
                 "read");
    out = std::move(bytes);
  });
  return out;
}

bool SqliteStore::remove_music(const std::string& id) {
  bool removed = false;
  locked([&] {
    Immediate t(db_);
    Statement d(db_, "DELETE FROM music WHERE score_id = ?1");
    d.text(1, id);
    d.step();
    removed = sqlite3_changes(db_) > 0;
    t.commit();
    after_write();
  });
  return removed;
}

}  // namespace server::storage
