// `arabesque serve`: the rehearsal service's entry point.
#pragma once

namespace server {

// Parses the serve flags (argv[first..argc)), runs the service until SIGINT/SIGTERM, drains
// (stops accepting, closes every WebSocket with 1001, finishes answers in progress) and returns
// the exit code: 0 after a drain, 1 when it cannot start, 2 usage.
int serve(int argc, char** argv, int first);
// `arabesque migrate` (server/migrate.cpp): a SQLite store's scores into PostgreSQL.
int migrate(int argc, char** argv, int first);

}  // namespace server
