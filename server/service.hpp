// The state the service's parts share: settings, storage, rooms, metrics and a cache of
// compiled score revisions. Owned by server::run() for the whole life of the process;
// everything here is thread-safe.
#pragma once


#include <atomic>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "engine/avatar/rig.hpp"
#include "server/config.hpp"
#include "server/io_pool.hpp"
#include "server/metrics.hpp"
#include "server/rooms/registry.hpp"
#include "server/scores/compiled.hpp"
#include "server/storage/store.hpp"

namespace server {

class ScaleOut;

// The most recently used compiled revisions, by (score id, revision, avatar id: the body it was
// solved on, empty for the service's): at most kCapacity of them and kCapacityBytes together
// (Compiled::bytes); the newest is kept whatever its size.
class CompiledCache {
 public:
  static constexpr std::size_t kCapacity = 16;
  static constexpr std::size_t kCapacityBytes = 256u << 20;
  std::size_t bytes();
  std::shared_ptr<const scores::Compiled> find(const std::string& id, int revision,
                                               const std::string& avatar = {});
  void put(const std::string& id, int revision, std::shared_ptr<const scores::Compiled> c,
           const std::string& avatar = {});
  void forget(const std::string& id);         // every entry of score `id`
  void forget_avatar(const std::string& avatar);  // every entry solved on that avatar

 private:
  struct Entry {
    std::string id;
    int revision;
    std::string avatar;
    std::shared_ptr<const scores::Compiled> compiled;
  };
  std::mutex mu_;
  std::list<Entry> entries_;  // most recent first
  std::size_t bytes_ = 0;
};

struct Service {
  Service(Config c, std::unique_ptr<storage::Store> s, IoPool& pool);
  ~Service();
  const Config config;
  const std::unique_ptr<storage::Store> store;
  IoPool& io;  // the I/O shards: connections and rooms are spread over them
  Metrics metrics;
  rooms::Registry rooms;
  CompiledCache cache;
  std::atomic<bool> draining{false};
  std::atomic<int> exports_running{0};  // exports being written (http/api.hpp)
  // serve --avatar: the rig every score is solved on and exported into, and its GLB (what
  // /api/avatar.glb serves); null / empty: the generated default dancer. Set once by serve()
  // before the listener starts.
  std::shared_ptr<const engine::avatar::Rig> avatar;
  std::string avatar_glb;
  const engine::skeleton::Skeleton* body() const { return avatar ? &avatar->skeleton : nullptr; }
  // The shared mode (--store postgresql://): room rows shared by the instances; null with
  // SQLite. Set once by serve() before the listener starts; declared last, so it goes first.
  std::unique_ptr<ScaleOut> scale_out;

  // A revision's compiled form (from the cache, or compiled now from the stored text).
  // nullptr when the stored text no longer compiles (an engine change); throws StoreError.
  std::shared_ptr<const scores::Compiled> compiled(const storage::Revision& r);
  // The revision solved on the stored avatar `avatar_id` (POST /api/avatars; empty: as
  // compiled()), from the cache or compiled now on the avatar's proportions: errors when the
  // score cannot be danced on that body (the rules' messages) or the avatar does not exist (one
  // message naming it). Throws StoreError.
  scores::CompileResult compiled_on(const storage::Revision& r, const std::string& avatar_id);
  // A stored avatar loaded as a rig; null when there is no such avatar or it no longer loads.
  // Throws StoreError.
  std::shared_ptr<const engine::avatar::Rig> stored_avatar(const std::string& id);
};

// Random ids: "s-" / "r-" / "a-" + 12 lowercase hex digits.
std::string new_id(const char* prefix);

// Loads the bundled example scores (`config.bundled_dir`/*.bmn) into the store as scores
// "ex-<file stem>"; an invalid file is skipped with a log line on stderr. A file whose text
// differs from the stored latest revision becomes a new revision.
void load_bundled(Service& s);

}  // namespace server
