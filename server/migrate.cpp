// `arabesque migrate`: copies the scores of a SQLite data folder into a PostgreSQL store, every
// revision with its number and time. Idempotent: a score already in PostgreSQL is left as it is
// (and named). Exit status 0 when everything was copied or already there, 1 on a failure, 2 on
// usage.
#include <cstring>
#include <iostream>
#include <string>

#include "server/storage/pg_store.hpp"
#include "server/storage/sqlite_store.hpp"

namespace server {

namespace {
constexpr const char* kMigrateUsage =
    "usage: arabesque migrate --data DIR --store postgresql://...\n"
    "\n"
    "Copies every score of DIR/arabesque.db (the SQLite store of `serve --data DIR`), with all of\n"
    "its revisions and its recording, and every avatar, into the PostgreSQL database of `serve\n"
    "--store URI` (creating its schema). A score or avatar whose id is in PostgreSQL already is\n"
    "skipped. Run it with the services stopped or before they switch to --store; it may be run\n"
    "again.\n";
}  // namespace

int migrate(int argc, char** argv, int first) {
  std::string data, store;
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kMigrateUsage;
      return 0;
    }
    if ((a == "--data" || a == "--store") && i + 1 < argc) {
      (a == "--data" ? data : store) = argv[++i];
      continue;
    }
    std::cerr << "arabesque migrate: unexpected \"" << a << "\"\n" << kMigrateUsage;
    return 2;
  }
  if (data.empty() || store.rfind("postgres", 0) != 0) {
    std::cerr << "arabesque migrate: give --data DIR and --store postgresql://...\n"
              << kMigrateUsage;
    return 2;
  }
  try {
    auto from = storage::SqliteStore::open(data);
    auto to = storage::PgStore::open(store);
    int copied = 0, skipped = 0, recordings = 0;
    for (const auto& latest : from->list()) {
      std::vector<storage::Revision> revs;
      for (int r = 1; r <= latest.revision; ++r)
        if (auto rev = from->get(latest.id, r)) revs.push_back(std::move(*rev));
      if (to->import_score(revs)) {
        ++copied;
      } else {
        ++skipped;
        std::cerr << "arabesque migrate: " << latest.id << " is in " << to->where()
                  << " already: left as it is\n";
      }
      // the score's recording, unless the target has one (so a migration cut off between a
      // score and its recording completes when run again)
      if (const auto m = from->music_meta(latest.id); m && !to->music_meta(latest.id)) {
        const auto bytes = from->read_music(latest.id, 0, m->size);
        if (bytes && to->put_music(latest.id, m->content_type, *bytes, m->sha256)) ++recordings;
      }
    }
    // the avatars (POST /api/avatars) the target does not have; their upload time becomes the
    // copy's
    int avatars = 0;
    for (const auto& a : from->list_avatars()) {
      if (to->avatar_meta(a.id)) continue;
      if (const auto glb = from->read_avatar(a.id)) {
        to->create_avatar(a, *glb);
        ++avatars;
      }
    }
    std::cerr << "arabesque migrate: " << copied << " score(s) copied, " << skipped
              << " already there, " << recordings << " recording(s) copied, " << avatars
              << " avatar(s) copied, from "
              << from->where() << " to " << to->where() << "\n";
    return 0;
  } catch (const storage::StoreError& e) {
    std::cerr << "arabesque migrate: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace server
