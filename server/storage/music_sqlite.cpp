// The music block of Store (store.hpp) in SQLite: one row of the `music` table per score
// (schema in sqlite_store.cpp; the row goes with its score by ON DELETE CASCADE), the recording in one
// BLOB column. Writes are one IMMEDIATE transaction committed with synchronous=FULL before the
// call returns; reads of a range use SQLite's incremental BLOB I/O (sqlite3_blob_read), which
// reads only the pages that hold the range.
#include <sqlite3.h>

#include <algorithm>
#include <string>

#include "server/storage/sqlite_common.hpp"
#include "server/storage/sqlite_store.hpp"

namespace server::storage {

using namespace sqlite;

bool SqliteStore::put_music(const std::string& id, const std::string& content_type,
                      std::string_view bytes, const std::string& sha256_hex) {
  bool stored = false;
  locked([&] {
    Transaction t(db_);
    Stmt exists(db_, "SELECT 1 FROM scores WHERE id = ?1");
    exists.bind(1, id);
    if (!exists.step()) return;
    Stmt put(db_,
                  "INSERT INTO music(score_id, content_type, size, sha256, created_us, bytes) "
                  "VALUES(?1, ?2, ?3, ?4, ?5, ?6) "
                  "ON CONFLICT(score_id) DO UPDATE SET content_type = excluded.content_type, "
                  "size = excluded.size, sha256 = excluded.sha256, "
                  "created_us = excluded.created_us, bytes = excluded.bytes");
    put.bind(1, id)
        .bind(2, content_type)
        .bind(3, static_cast<std::int64_t>(bytes.size()))
        .bind(4, sha256_hex)
        .bind(5, now_us())
        .bind_blob(6, bytes);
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
    Stmt q(db_, "SELECT content_type, size, sha256, created_us FROM music WHERE score_id = ?1");
    q.bind(1, id);
    if (!q.step()) return;
    out = MusicMeta{q.text(0), static_cast<std::uint64_t>(q.integer(1)), q.text(2), q.integer(3)};
  });
  return out;
}

std::optional<std::string> SqliteStore::read_music(const std::string& id, std::uint64_t offset,
                                             std::uint64_t length) {
  std::optional<std::string> out;
  locked([&] {
    // one read transaction, so that the row found is the row read
    exec(db_, "BEGIN");
    struct End {
      sqlite3* db;
      ~End() { sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr); }
    } end{db_};
    Stmt q(db_, "SELECT rowid FROM music WHERE score_id = ?1");
    q.bind(1, id);
    if (!q.step()) return;
    const sqlite3_int64 row = q.integer(0);
    sqlite3_blob* blob = nullptr;
    const int rc = sqlite3_blob_open(db_, "main", "music", "bytes", row, 0, &blob);
    struct Close {
      sqlite3_blob* b;
      ~Close() { sqlite3_blob_close(b); }
    } close{blob};
    if (rc != SQLITE_OK) fail(db_, rc, "music open");
    const auto size = static_cast<std::uint64_t>(sqlite3_blob_bytes(blob));
    const std::uint64_t from = std::min(offset, size);
    const std::uint64_t n = std::min(length, size - from);
    std::string bytes(n, '\0');
    if (n) {
      const int read = sqlite3_blob_read(blob, bytes.data(), static_cast<int>(n), static_cast<int>(from));
      if (read != SQLITE_OK) fail(db_, read, "music read");
    }
    out = std::move(bytes);
  });
  return out;
}

bool SqliteStore::remove_music(const std::string& id) {
  return remove_rows("DELETE FROM music WHERE score_id = ?1", id);
}

}  // namespace server::storage
