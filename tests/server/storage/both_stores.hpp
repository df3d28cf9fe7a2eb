// A test fixture parameterised over both Store implementations: "sqlite" (a temporary folder)
// and "postgresql" (a fresh database of the throwaway test cluster, tests/server/support/
// pg_cluster.hpp; skipped with its reason when PostgreSQL is not installed).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "server/storage/pg_store.hpp"
#include "server/storage/sqlite_store.hpp"
#include "tests/server/support/pg_cluster.hpp"

namespace server::storage {

class BothStores : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (pg()) {
      if (const std::string m = test_server::PgCluster::missing(); !m.empty()) GTEST_SKIP() << m;
      static std::atomic<int> n{0};
      uri_ = test_server::PgCluster::shared().create_database(
          "stores_" + std::to_string(getpid()) + "_" + std::to_string(n++));
    } else {
      std::string tmpl = "/tmp/arabesque-store-XXXXXX";
      ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
      dir_ = tmpl;
    }
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  bool pg() const { return GetParam() == "postgresql"; }
  // Opens (again, for a reopening test) the store under test.
  std::unique_ptr<Store> open() {
    if (pg()) return PgStore::open(uri_);
    return SqliteStore::open(dir_);
  }
  std::filesystem::path dir_;  // sqlite
  std::string uri_;            // postgresql
};

}  // namespace server::storage
