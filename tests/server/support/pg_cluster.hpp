// A throwaway PostgreSQL cluster for the tests: initdb and pg_ctl from
// /usr/lib/postgresql/15/bin (ARABESQUE_PG_BIN overrides the folder), run as the `postgres` user
// through runuser when the tests run as root (PostgreSQL refuses root), listening only on a unix
// socket inside the cluster's own folder (no TCP port, nothing shared with other runs). The test
// cluster runs with fsync=off: it is thrown away, and the durability under test is the
// service's (a write is acknowledged after COMMIT), not the disk's.
#pragma once

#include <memory>
#include <string>

namespace test_server {

class PgCluster {
 public:
  // Empty when initdb, pg_ctl and postgres are there; else what is missing (a skip message).
  static std::string missing();
  // Initialises a cluster in `dir` (a fresh temporary folder when empty, removed by the
  // destructor) unless one is there, and starts it. Throws std::runtime_error with the log.
  explicit PgCluster(std::string dir = {});
  ~PgCluster();  // stops the server (when this object started it) and removes an owned folder
  PgCluster(const PgCluster&) = delete;
  PgCluster& operator=(const PgCluster&) = delete;

  void start();  // pg_ctl start -w (no-op when running)
  void stop();   // pg_ctl stop -m fast -w: clients lose their connections
  bool running() const { return running_; }
  const std::string& dir() const { return dir_; }
  // The URI of database `db` (postgresql://postgres@/db?host=DIR).
  std::string uri(const std::string& db) const;
  // Creates database `db` unless it exists; returns its URI.
  std::string create_database(const std::string& db);

  // The cluster the tests of this process share: the one ctest's fixture started in
  // $ARABESQUE_TEST_PG (left running at exit), else one of this process's own (stopped and
  // removed at exit).
  static PgCluster& shared();
  // A running cluster in `dir` started by another process; the destructor leaves it running.
  static std::unique_ptr<PgCluster> attach(const std::string& dir);
  void leave_running() { stop_at_end_ = false; }  // the destructor will not stop it
  void remove_at_end() { owned_dir_ = true; }     // the destructor removes dir()

 private:
  PgCluster(std::string dir, bool attach);
  std::string dir_;
  bool owned_dir_ = false;
  bool running_ = false;
  bool stop_at_end_ = true;
};

}  // namespace test_server
