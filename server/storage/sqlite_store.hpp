// The embedded Store: one SQLite database (WAL journal, synchronous=FULL) in the data folder, so
// that a call that returned has been committed to disk and survives a crash or `kill -9` of the
// process. The default of `arabesque serve` (no database server needed).
//
// Contract, besides Store's:
//  - open() refuses a database it cannot trust, with a message naming the file: one that fails
//    `PRAGMA quick_check`, an existing 0-byte file, or a write-ahead log whose header is
//    damaged (SQLite would silently drop the commits in it). A corruption found later makes
//    every call fail with `corrupt` (HTTP 503) and healthy() false until the restart.
//  - The quota (StoreOptions::max_bytes) covers the database file, its WAL and its
//    shared-memory file: the database may hold kQuotaDatabaseShare of it, and the WAL is
//    checkpointed and truncated after every write.
#pragma once

#include "server/storage/store.hpp"

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>

struct sqlite3;

namespace server::storage {

struct StoreOptions {
  std::uint64_t max_bytes = 0;  // quota of the database, its WAL and -shm files; 0: none
};

inline constexpr double kQuotaDatabaseShare = 0.45;

class SqliteStore final : public Store {
 public:
  // Opens (creating if needed) `dir`/arabesque.db. Throws StoreError.
  static std::unique_ptr<SqliteStore> open(const std::filesystem::path& dir, StoreOptions o = {});
  ~SqliteStore() override;

  Revision create(const std::string& id, const std::string& title, const std::string& summary,
                  const std::string& text) override;
  std::optional<Revision> add_revision(const std::string& id, const std::string& title,
                                       const std::string& summary,
                                       const std::string& text) override;
  std::optional<Revision> get(const std::string& id, std::optional<int> revision = {}) override;
  std::vector<Revision> list() override;
  bool remove(const std::string& id) override;
  bool healthy() override;
  const std::string& where() const override { return path_; }
  std::vector<std::pair<std::string, std::uint64_t>> local_files() const override;
  bool put_music(const std::string& id, const std::string& content_type, std::string_view bytes,
                 const std::string& sha256_hex) override;
  std::optional<MusicMeta> music_meta(const std::string& id) override;
  std::optional<std::string> read_music(const std::string& id, std::uint64_t offset,
                                        std::uint64_t length) override;
  bool remove_music(const std::string& id) override;
  AvatarMeta create_avatar(const AvatarMeta& meta, std::string_view glb) override;
  std::vector<AvatarMeta> list_avatars() override;
  std::optional<AvatarMeta> avatar_meta(const std::string& id) override;
  std::optional<std::string> read_avatar(const std::string& id) override;
  bool remove_avatar(const std::string& id) override;
  // The database file's path.
  const std::string& path() const { return path_; }

 private:
  SqliteStore(sqlite3* db, std::string path, bool quota);
  template <class F>
  auto guarded(F&& f);  // runs f under the mutex; records a corruption
  void after_write();   // the WAL checkpoint of a store with a quota
  // guarded() for the store's other translation units (music_sqlite.cpp, avatar_sqlite.cpp)
  void locked(const std::function<void()>& f);
  // Deletes the rows `sql` (a DELETE with one parameter, ?1 = key) selects, in one transaction
  // under the mutex; true when it deleted any.
  bool remove_rows(const char* sql, const std::string& key);
  sqlite3* db_;
  const std::string path_;
  const bool quota_;
  std::mutex mu_;
  std::atomic<bool> corrupt_{false};
};

}  // namespace server::storage
