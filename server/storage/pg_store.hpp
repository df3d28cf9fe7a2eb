// The shared Store: a PostgreSQL database (libpq), so that many instances of the service hold
// the same scores and revisions. Selected by `arabesque serve --store postgresql://...`.
//
// Contract, besides Store's:
//  - A write returns after PostgreSQL acknowledged its COMMIT (with the server's
//    synchronous_commit, on by default: flushed to the server's WAL).
//  - open() connects and creates or migrates the schema (table arabesque_schema holds its
//    version, kSchemaVersion; instances starting together migrate one at a time under an
//    advisory lock). A database written by a newer schema is refused.
//  - A lost connection (the server stopped, restarted, unreachable) makes the call throw
//    `unavailable` (HTTP 503) and healthy() false; every later call reconnects first, and a
//    monitor thread pings the server every kPgPingMs (reconnecting when needed), so the store
//    and healthy() recover by themselves as soon as the server answers. healthy() returns what
//    the last call or ping found: it never touches the network (it is answered on an I/O
//    thread). A call whose connection
//    was found lost before its COMMIT was sent is retried once on a new connection; one lost
//    during its COMMIT is not (its outcome is unknown to the caller, who sees 503).
//  - SQLSTATE 53100 (disk full) is `full`; XX001/XX002 (data or index corrupted) `corrupt`;
//    anything else `unavailable`.
//  - Connecting gives up after connect_timeout seconds (2 unless the URI sets it).
#pragma once

#include "server/storage/pg_common.hpp"
#include "server/storage/store.hpp"

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

namespace server::storage {

// 1: scores, revisions; 2: rooms; 3: presence; 4: music; 5: avatars, a room's avatar
inline constexpr int kPgSchemaVersion = 5;
inline constexpr int kPgPingMs = 500;

class PgStore final : public Store {
 public:
  // Connects to `uri` (postgresql://...) and creates or migrates the schema. Throws StoreError.
  static std::unique_ptr<PgStore> open(const std::string& uri);
  ~PgStore() override;

  Revision create(const std::string& id, const std::string& title, const std::string& summary,
                  const std::string& text) override;
  std::optional<Revision> add_revision(const std::string& id, const std::string& title,
                                       const std::string& summary,
                                       const std::string& text) override;
  std::optional<Revision> get(const std::string& id, std::optional<int> revision = {}) override;
  std::vector<Revision> list() override;
  bool remove(const std::string& id) override;
  bool healthy() override;
  const std::string& where() const override { return where_; }
  std::vector<std::pair<std::string, std::uint64_t>> local_files() const override { return {}; }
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

  // Imports one score with all of its revisions (1..n, in order, their created_us kept) in one
  // transaction (`arabesque migrate`); false, changing nothing, when the id exists already.
  bool import_score(const std::vector<Revision>& revisions);

  // `uri` with the password (if any) replaced by "***", for messages and logs.
  static std::string redact(const std::string& uri);

 private:
  explicit PgStore(std::string uri);
  void monitor();  // the ping thread's loop
  const std::string uri_;
  const std::string where_;
  pg::Connection db_;
  std::mutex stop_mu_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;
  std::thread monitor_;
};

}  // namespace server::storage
