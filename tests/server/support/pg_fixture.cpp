// ctest's fixture for the PostgreSQL tests: `pg_fixture start DIR` initialises and starts a
// throwaway cluster in DIR that the tests of the run share (they find it in $ARABESQUE_TEST_PG),
// `pg_fixture stop DIR` stops it and removes DIR. Without the PostgreSQL binaries both say so and
// succeed (the tests then skip).
#include "tests/server/support/pg_cluster.hpp"

#include <filesystem>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  using test_server::PgCluster;
  if (argc != 3 || (std::string(argv[1]) != "start" && std::string(argv[1]) != "stop")) {
    std::cerr << "usage: pg_fixture start|stop DIR\n";
    return 2;
  }
  const std::string dir = argv[2];
  if (const std::string m = PgCluster::missing(); !m.empty()) {
    std::cout << m << "\n";
    return 0;
  }
  try {
    if (std::string(argv[1]) == "start") {
      // a cluster left by an interrupted run
      if (std::filesystem::exists(dir + "/data/postmaster.pid")) PgCluster::attach(dir)->stop();
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
      PgCluster c(dir);
      c.leave_running();
      std::cout << "PostgreSQL test cluster running in " << dir << "\n";
    } else {
      auto c = PgCluster::attach(dir);
      c->stop();
      c->remove_at_end();
    }
  } catch (const std::exception& e) {
    std::cerr << "pg_fixture: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
