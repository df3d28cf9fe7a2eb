// Durable storage of scores and their revisions: one SQLite database (WAL journal,
// synchronous=FULL), so that a call that returned has been committed to disk and survives a
// crash or `kill -9` of the process.
//
// Contract:
//  - Every write is one transaction: it is either wholly stored or not at all.
//  - Failures throw StoreError: `full` (the disk or the quota is full: HTTP 507) or
//    `unavailable` (any other database failure: HTTP 503). Nothing is half-stored then.
//  - Thread-safe: calls are serialized by an internal mutex (one connection).
//  - open() refuses a database it cannot trust, with a message naming the file: one that fails
//    `PRAGMA quick_check`, an existing 0-byte file, or a write-ahead log whose header is
//    damaged (SQLite would silently drop the commits in it). A corruption found later makes
//    every call fail with `corrupt` (HTTP 503) and healthy() false until the restart.
//  - The quota (StoreOptions::max_bytes) covers the database file, its WAL and its
//    shared-memory file: the database may hold kQuotaDatabaseShare of it, and the WAL is
//    checkpointed and truncated after every write.
//  - Revisions are numbered 1, 2, ... per score; old revisions stay readable until the score is
//    deleted, which removes all of them.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;

namespace server::storage {

class StoreError : public std::runtime_error {
 public:
  enum class Kind { full, unavailable, corrupt };
  StoreError(Kind k, const std::string& what) : std::runtime_error(what), kind_(k) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

struct Revision {
  std::string id;               // score id
  int revision = 1;             // this revision's number, >= 1
  int latest = 1;               // the score's newest revision number
  std::int64_t created_us = 0;  // CLOCK_REALTIME of the commit, microseconds since the epoch
  std::string title;
  std::string summary;  // JSON object written by the service (title, dancers, bars, ...)
  std::string text;     // the BMN source; empty in list()
};

struct StoreOptions {
  std::uint64_t max_bytes = 0;  // quota of the database, its WAL and -shm files; 0: none
};

inline constexpr double kQuotaDatabaseShare = 0.45;

// A score's stored recording (see the music block of Store).
struct MusicMeta {
  std::string content_type;     // canonical media type ("audio/mpeg", ...)
  std::uint64_t size = 0;       // bytes
  std::string sha256;           // lower-case hex of the bytes' SHA-256 (the HTTP ETag's value)
  std::int64_t created_us = 0;  // CLOCK_REALTIME of the commit, microseconds since the epoch
};

class Store {
 public:
  // Opens (creating if needed) `dir`/arabesque.db. Throws StoreError.
  static std::unique_ptr<Store> open(const std::filesystem::path& dir, StoreOptions o = {});
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Inserts a new score `id` with revision 1. Throws StoreError (also if `id` exists).
  Revision create(const std::string& id, const std::string& title, const std::string& summary,
                  const std::string& text);
  // Appends a revision; nullopt when the score does not exist.
  std::optional<Revision> add_revision(const std::string& id, const std::string& title,
                                       const std::string& summary, const std::string& text);
  // The latest revision, or revision `revision`; nullopt when absent.
  std::optional<Revision> get(const std::string& id, std::optional<int> revision = {});
  // The latest revision of every score (without text), oldest score first.
  std::vector<Revision> list();
  // Removes the score and all its revisions; false when it did not exist.
  bool remove(const std::string& id);

  // ---- music: one recording per score (implemented in server/storage/music_sqlite.cpp) ----
  // Stored with the scores' guarantees (one transaction, returned after the commit); the
  // recording goes with its score's deletion and counts against the quota. Throws StoreError.
  // Stores (or replaces) the recording of score `id`; false when there is no such score.
  bool put_music(const std::string& id, const std::string& content_type, std::string_view bytes,
                 const std::string& sha256_hex);
  // The recording's description; nullopt when the score has none (or does not exist).
  std::optional<MusicMeta> music_meta(const std::string& id);
  // Bytes [offset, offset + length) of the recording, clipped to its end, read incrementally
  // (a range never loads the whole recording); nullopt when the score has no recording.
  std::optional<std::string> read_music(const std::string& id, std::uint64_t offset,
                                        std::uint64_t length);
  // Removes the recording; false when there was none.
  bool remove_music(const std::string& id);
  // ---- end of music ----

  // True when the database answers a trivial query and no corruption was seen. Never waits for
  // a write in progress (a busy store is a healthy one).
  bool healthy();
  // The database file's path.
  const std::string& path() const { return path_; }

 private:
  Store(sqlite3* db, std::string path, bool quota);
  template <class F>
  auto guarded(F&& f);  // runs f under the mutex; records a corruption
  void after_write();   // the WAL checkpoint of a store with a quota
  // guarded() for the store's other translation units (music_sqlite.cpp)
  void locked(const std::function<void()>& f);
  sqlite3* db_;
  const std::string path_;
  const bool quota_;
  std::mutex mu_;
  std::atomic<bool> corrupt_{false};
};

}  // namespace server::storage
