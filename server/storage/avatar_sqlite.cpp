// The avatars block of Store (store.hpp) in SQLite: one row of the `avatars` table per avatar
// (schema in sqlite_store.cpp), the GLB in one BLOB column. Writes are one IMMEDIATE
// transaction committed with synchronous=FULL before the call returns.
#include <sqlite3.h>

#include <string>

#include "server/storage/sqlite_common.hpp"
#include "server/storage/sqlite_store.hpp"

namespace server::storage {

using namespace sqlite;

namespace {

constexpr const char* kAvatarColumns = "id, name, summary, size, sha256, created_us";

AvatarMeta avatar_at(Stmt& q) {
  return AvatarMeta{q.text(0), q.text(1), q.text(2), static_cast<std::uint64_t>(q.integer(3)),
                    q.text(4), q.integer(5)};
}

}  // namespace

AvatarMeta SqliteStore::create_avatar(const AvatarMeta& meta, std::string_view glb) {
  AvatarMeta out = meta;
  locked([&] {
    Transaction t(db_);
    out.created_us = now_us();
    out.size = glb.size();
    Stmt put(db_,
             "INSERT INTO avatars(id, name, summary, size, sha256, created_us, bytes) "
             "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    put.bind(1, out.id)
        .bind(2, out.name)
        .bind(3, out.summary)
        .bind(4, static_cast<std::int64_t>(out.size))
        .bind(5, out.sha256)
        .bind(6, out.created_us)
        .bind_blob(7, glb);
    put.step();
    t.commit();
    after_write();
  });
  return out;
}

std::vector<AvatarMeta> SqliteStore::list_avatars() {
  std::vector<AvatarMeta> out;
  locked([&] {
    const std::string sql =
        std::string("SELECT ") + kAvatarColumns + " FROM avatars ORDER BY created_us, id";
    Stmt q(db_, sql.c_str());
    while (q.step()) out.push_back(avatar_at(q));
  });
  return out;
}

std::optional<AvatarMeta> SqliteStore::avatar_meta(const std::string& id) {
  std::optional<AvatarMeta> out;
  locked([&] {
    const std::string sql = std::string("SELECT ") + kAvatarColumns + " FROM avatars WHERE id = ?1";
    Stmt q(db_, sql.c_str());
    q.bind(1, id);
    if (q.step()) out = avatar_at(q);
  });
  return out;
}

std::optional<std::string> SqliteStore::read_avatar(const std::string& id) {
  std::optional<std::string> out;
  locked([&] {
    Stmt q(db_, "SELECT bytes FROM avatars WHERE id = ?1");
    q.bind(1, id);
    if (!q.step()) return;
    out = q.blob(0);
  });
  return out;
}

bool SqliteStore::remove_avatar(const std::string& id) {
  return remove_rows("DELETE FROM avatars WHERE id = ?1", id);
}

}  // namespace server::storage
