// The Store contract, run against both implementations (SQLite in a temporary folder, PostgreSQL
// in a fresh database of the throwaway test cluster), then each implementation's own promises.
#include "server/storage/pg_store.hpp"
#include "server/storage/sqlite_store.hpp"
#include "tests/server/support/pg_cluster.hpp"
#include "tests/server/storage/both_stores.hpp"

#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <thread>

namespace server::storage {
namespace {

using test_server::PgCluster;

std::string fresh_db_name() {
  static std::atomic<int> n{0};
  return "store_" + std::to_string(getpid()) + "_" + std::to_string(n++);
}

// Runs one SQL statement on `uri` (test set-up); fails the test on an error.
void sql(const std::string& uri, const std::string& statement) {
  PGconn* c = PQconnectdb(uri.c_str());
  ASSERT_EQ(PQstatus(c), CONNECTION_OK) << PQerrorMessage(c);
  PGresult* r = PQexec(c, statement.c_str());
  EXPECT_TRUE(PQresultStatus(r) == PGRES_COMMAND_OK || PQresultStatus(r) == PGRES_TUPLES_OK)
      << PQresultErrorMessage(r);
  PQclear(r);
  PQfinish(c);
}

class StoreContract : public BothStores {};

INSTANTIATE_TEST_SUITE_P(Stores, StoreContract, ::testing::Values("sqlite", "postgresql"),
                         [](const auto& p) { return p.param; });

TEST_P(StoreContract, CreateReviseGetListRemove) {
  auto s = open();
  const Revision a = s->create("s-1", "One", R"({"bars":1})", "bmn 1\n");
  EXPECT_EQ(a.revision, 1);
  EXPECT_GT(a.created_us, 0);
  const auto b = s->add_revision("s-1", "One b", R"({"bars":2})", "bmn 1\n# two\n");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->revision, 2);
  EXPECT_FALSE(s->add_revision("nope", "x", "{}", "x"));
  s->create("s-2", "Two", "{}", "two");

  EXPECT_EQ(s->get("s-1")->text, "bmn 1\n# two\n");
  EXPECT_EQ(s->get("s-1")->latest, 2);
  EXPECT_EQ(s->get("s-1", 1)->text, "bmn 1\n");
  EXPECT_EQ(s->get("s-1", 1)->title, "One");
  EXPECT_EQ(s->get("s-1", 1)->latest, 2);
  EXPECT_EQ(s->get("s-1", 1)->created_us, a.created_us);
  EXPECT_FALSE(s->get("s-1", 3));
  EXPECT_FALSE(s->get("s-9"));

  const auto list = s->list();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].id, "s-1");
  EXPECT_EQ(list[0].revision, 2);
  EXPECT_EQ(list[0].title, "One b");
  EXPECT_TRUE(list[0].text.empty());

  EXPECT_TRUE(s->remove("s-1"));
  EXPECT_FALSE(s->remove("s-1"));
  EXPECT_FALSE(s->get("s-1", 1));
  EXPECT_EQ(s->list().size(), 1u);
  EXPECT_TRUE(s->healthy());
}

TEST_P(StoreContract, TextSurvivesByteForByte) {
  auto s = open();
  const std::string text =
      "bmn 1\ntitle \"Ça, 'quoted' \\\\ $1 ; DROP TABLE scores; --\"\n\t\xe2\x99\xab\n";
  s->create("s-1", "Ça va", R"({"t":"é"})", text);
  EXPECT_EQ(s->get("s-1")->text, text);
  EXPECT_EQ(s->get("s-1")->title, "Ça va");
  EXPECT_EQ(s->get("s-1")->summary, R"({"t":"é"})");
}

TEST_P(StoreContract, DuplicateIdIsAnErrorAndChangesNothing) {
  auto s = open();
  s->create("s-1", "One", "{}", "a");
  EXPECT_THROW(s->create("s-1", "Again", "{}", "b"), StoreError);
  EXPECT_EQ(s->get("s-1")->text, "a");
  EXPECT_EQ(s->list().size(), 1u);
  s->create("s-2", "Two", "{}", "b");  // the store still works after the failed transaction
  EXPECT_EQ(s->list().size(), 2u);
}

TEST_P(StoreContract, ACommittedWriteSurvivesSigkill) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto s = open();
    s->create("s-1", "One", "{}", "committed");
    raise(SIGKILL);  // no destructor, no close: as kill -9 right after the 201
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  auto s = open();
  ASSERT_TRUE(s->get("s-1"));
  EXPECT_EQ(s->get("s-1")->text, "committed");
}

TEST_P(StoreContract, AReopenedStoreHoldsEverything) {
  {
    auto s = open();
    s->create("s-1", "One", "{}", "a");
    s->add_revision("s-1", "One", "{}", "b");
  }
  auto s = open();
  EXPECT_EQ(s->get("s-1")->latest, 2);
  EXPECT_EQ(s->get("s-1", 1)->text, "a");
}

// --- SQLite only

class SqliteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = "/tmp/arabesque-store-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SqliteStoreTest, WalAndFullSync) {
  auto s = SqliteStore::open(dir_);
  s->create("s-1", "One", "{}", "a");
  EXPECT_TRUE(std::filesystem::exists(dir_ / "arabesque.db-wal"));
  EXPECT_EQ(s->local_files().size(), 3u);
  EXPECT_GT(s->local_files()[0].second, 0u);
}

TEST_F(SqliteStoreTest, AFullStorageThrowsFullAndStoresNothing) {
  auto s = SqliteStore::open(dir_, StoreOptions{64 * 1024});
  s->create("s-1", "One", "{}", "small");
  const std::string big(512 * 1024, 'x');
  try {
    s->create("s-2", "Big", "{}", big);
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreError::Kind::full);
  }
  EXPECT_FALSE(s->get("s-2"));
  EXPECT_THROW(s->add_revision("s-1", "Big", "{}", big), StoreError);
  EXPECT_EQ(s->get("s-1")->latest, 1);
  EXPECT_EQ(s->list().size(), 1u);
  s->create("s-3", "Small again", "{}", "fits");  // the store still works
  EXPECT_TRUE(s->get("s-3"));
}

TEST_F(SqliteStoreTest, AnUnopenableFolderIsUnavailable) {
  try {
    SqliteStore::open("/proc/arabesque-cannot-be-here");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreError::Kind::unavailable);
  }
}

// --- PostgreSQL only

class PgStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string m = PgCluster::missing(); !m.empty()) GTEST_SKIP() << m;
  }
};

TEST_F(PgStoreTest, AnUnreachableServerIsUnavailableAndNamed) {
  try {
    PgStore::open("postgresql://postgres@/nope?host=/proc/arabesque-no-socket-here");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreError::Kind::unavailable);
    EXPECT_NE(std::string(e.what()).find("/proc/arabesque-no-socket-here"), std::string::npos)
        << e.what();
  }
}

TEST_F(PgStoreTest, ThePasswordIsNeverShown) {
  EXPECT_EQ(PgStore::redact("postgresql://ann:s3cret@db.example:5432/arabesque"),
            "postgresql://ann:***@db.example:5432/arabesque");
  EXPECT_EQ(PgStore::redact("postgresql://db/arabesque?user=ann&password=s3cret&x=1"),
            "postgresql://db/arabesque?user=ann&password=***&x=1");
  EXPECT_EQ(PgStore::redact("postgresql://ann@db/a"), "postgresql://ann@db/a");
}

TEST_F(PgStoreTest, TheSchemaVersionIsRecordedAndANewerOneRefused) {
  const std::string uri = PgCluster::shared().create_database(fresh_db_name());
  {
    auto s = PgStore::open(uri);
    s->create("s-1", "One", "{}", "a");
  }
  PgStore::open(uri);  // a second open migrates nothing and keeps the data
  EXPECT_TRUE(PgStore::open(uri)->get("s-1"));
  sql(uri, "UPDATE arabesque_schema SET version = " + std::to_string(kPgSchemaVersion + 1));
  try {
    PgStore::open(uri);
    FAIL() << "a newer schema was opened";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos) << e.what();
  }
}

TEST_F(PgStoreTest, InstancesStartingTogetherMigrateOnce) {
  const std::string uri = PgCluster::shared().create_database(fresh_db_name());
  std::atomic<int> opened{0};
  std::vector<std::thread> ts;
  for (int i = 0; i < 4; ++i)
    ts.emplace_back([&] {
      try {
        PgStore::open(uri);
        ++opened;
      } catch (const StoreError& e) {
        ADD_FAILURE() << e.what();
      }
    });
  for (auto& t : ts) t.join();
  EXPECT_EQ(opened, 4);
}

TEST_F(PgStoreTest, TwoInstancesRevisingOneScoreNeverForkItsNumbers) {
  const std::string uri = PgCluster::shared().create_database(fresh_db_name());
  auto a = PgStore::open(uri);
  auto b = PgStore::open(uri);
  a->create("s-1", "One", "{}", "r1");
  std::vector<int> got_a, got_b;
  auto revise = [](Store& s, std::vector<int>& got) {
    for (int i = 0; i < 20; ++i) got.push_back(s.add_revision("s-1", "One", "{}", "r")->revision);
  };
  std::thread ta([&] { revise(*a, got_a); });
  std::thread tb([&] { revise(*b, got_b); });
  ta.join();
  tb.join();
  std::set<int> all(got_a.begin(), got_a.end());
  all.insert(got_b.begin(), got_b.end());
  EXPECT_EQ(all.size(), 40u);
  EXPECT_EQ(*all.begin(), 2);
  EXPECT_EQ(*all.rbegin(), 41);
  EXPECT_EQ(b->get("s-1")->latest, 41);
}

TEST_F(PgStoreTest, AStoppedServerIsUnavailableThenTheStoreReconnects) {
  PgCluster own;  // its own cluster: the shared one keeps running for the other tests
  const std::string uri = own.create_database("arabesque");
  auto s = PgStore::open(uri);
  s->create("s-1", "One", "{}", "acknowledged");
  own.stop();
  for (int i = 0; i < 2;
       ++i) {  // the first call finds the connection lost, the second cannot connect
    try {
      s->create("s-2", "Two", "{}", "b");
      FAIL() << "a write succeeded with the server stopped";
    } catch (const StoreError& e) {
      EXPECT_EQ(e.kind(), StoreError::Kind::unavailable) << e.what();
    }
  }
  EXPECT_THROW(s->get("s-1"), StoreError);
  EXPECT_FALSE(s->healthy());
  own.start();
  // the store's own ping finds the server back, without a call
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!s->healthy() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(s->healthy());
  EXPECT_EQ(s->get("s-1")->text, "acknowledged");
  EXPECT_FALSE(s->get("s-2"));
  s->create("s-2", "Two", "{}", "b");
  EXPECT_EQ(s->list().size(), 2u);
}

TEST_F(PgStoreTest, AServerRestartedBetweenCallsCostsNoError) {
  PgCluster own;
  const std::string uri = own.create_database("arabesque");
  auto s = PgStore::open(uri);
  s->create("s-1", "One", "{}", "a");
  own.stop();
  own.start();
  // the lost connection is noticed before the call's first statement, or retried once
  EXPECT_EQ(s->get("s-1")->text, "a");
  s->add_revision("s-1", "One", "{}", "b");
  EXPECT_EQ(s->get("s-1")->latest, 2);
}

}  // namespace
}  // namespace server::storage
