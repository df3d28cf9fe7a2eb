// Durable storage of scores and their revisions, behind one interface with two implementations:
// SqliteStore (sqlite_store.hpp, the embedded default: one database file in the data folder) and
// PgStore (pg_store.hpp, a PostgreSQL database shared by many instances of the service).
//
// Contract (both implementations):
//  - Every write is one transaction, acknowledged (the call returns) only after its commit: it
//    is either wholly stored or not at all, and a returned write survives a crash or `kill -9`
//    of the process.
//  - Failures throw StoreError: `full` (the disk or the quota is full: HTTP 507),
//    `unavailable` (the database does not answer or failed otherwise: HTTP 503) or `corrupt`
//    (the database cannot be trusted: HTTP 503). Nothing is half-stored then.
//  - Thread-safe: calls are serialized by an internal mutex (one connection).
//  - Revisions are numbered 1, 2, ... per score; old revisions stay readable until the score is
//    deleted, which removes all of them.
//  - healthy() never waits for a call in progress (a busy store is a healthy one).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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

// A score's stored recording (see the music block of Store).
struct MusicMeta {
  std::string content_type;     // canonical media type ("audio/mpeg", ...)
  std::uint64_t size = 0;       // bytes
  std::string sha256;           // lower-case hex of the bytes' SHA-256 (the HTTP ETag's value)
  std::int64_t created_us = 0;  // CLOCK_REALTIME of the commit, microseconds since the epoch
};

// A stored avatar (see the avatars block of Store): the metadata; the GLB is read apart.
struct AvatarMeta {
  std::string id;
  std::string name;             // given at the upload (or the id)
  std::string summary;          // JSON object written by the service (bone mapping, height, ...)
  std::uint64_t size = 0;       // bytes of the GLB
  std::string sha256;           // lower-case hex of the GLB's SHA-256 (the HTTP ETag's value)
  std::int64_t created_us = 0;  // CLOCK_REALTIME of the commit, microseconds since the epoch
};

class Store {
 public:
  virtual ~Store() = default;
  Store() = default;
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Inserts a new score `id` with revision 1. Throws StoreError (also if `id` exists).
  virtual Revision create(const std::string& id, const std::string& title,
                          const std::string& summary, const std::string& text) = 0;
  // Appends a revision; nullopt when the score does not exist.
  virtual std::optional<Revision> add_revision(const std::string& id, const std::string& title,
                                               const std::string& summary,
                                               const std::string& text) = 0;
  // The latest revision, or revision `revision`; nullopt when absent.
  virtual std::optional<Revision> get(const std::string& id, std::optional<int> revision = {}) = 0;
  // The latest revision of every score (without text), oldest score first.
  virtual std::vector<Revision> list() = 0;
  // Removes the score and all its revisions; false when it did not exist.
  virtual bool remove(const std::string& id) = 0;

  // ---- music: one recording per score (SQLite: music_sqlite.cpp; PostgreSQL: pg_store.cpp) ----
  // Stored with the scores' guarantees (one transaction, returned after the commit); the
  // recording goes with its score's deletion and counts against the quota. Throws StoreError.
  // Stores (or replaces) the recording of score `id`; false when there is no such score.
  virtual bool put_music(const std::string& id, const std::string& content_type,
                         std::string_view bytes, const std::string& sha256_hex) = 0;
  // The recording's description; nullopt when the score has none (or does not exist).
  virtual std::optional<MusicMeta> music_meta(const std::string& id) = 0;
  // Bytes [offset, offset + length) of the recording, clipped to its end, read incrementally
  // (a range never loads the whole recording); nullopt when the score has no recording.
  virtual std::optional<std::string> read_music(const std::string& id, std::uint64_t offset,
                                                std::uint64_t length) = 0;
  // Removes the recording; false when there was none.
  virtual bool remove_music(const std::string& id) = 0;
  // ---- end of music ----

  // ---- avatars: humanoid rigs as GLB, by id (SQLite: avatar_sqlite.cpp; PostgreSQL:
  // pg_store.cpp). Stored with the scores' guarantees (one transaction, returned after the
  // commit), counted against the quota. Throws StoreError (also when `meta.id` exists).
  // Stores a new avatar; meta.created_us is ignored and the stored one returned.
  virtual AvatarMeta create_avatar(const AvatarMeta& meta, std::string_view glb) = 0;
  // Every avatar's metadata, oldest first.
  virtual std::vector<AvatarMeta> list_avatars() = 0;
  // The avatar's metadata; nullopt when there is no such avatar.
  virtual std::optional<AvatarMeta> avatar_meta(const std::string& id) = 0;
  // The avatar's GLB; nullopt when there is no such avatar.
  virtual std::optional<std::string> read_avatar(const std::string& id) = 0;
  // Removes the avatar; false when there was none.
  virtual bool remove_avatar(const std::string& id) = 0;
  // ---- end of avatars ----

  // True when the database answers a trivial query and no corruption was seen.
  virtual bool healthy() = 0;
  // Where the data lives, for messages: the database file, or the PostgreSQL URI without its
  // password.
  virtual const std::string& where() const = 0;
  // The store's files on this machine and their sizes in bytes (stat only, never waits for the
  // lock): the SQLite database, WAL and shared memory; none for PostgreSQL.
  virtual std::vector<std::pair<std::string, std::uint64_t>> local_files() const = 0;
};

}  // namespace server::storage
