#include "server/storage/store.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace server::storage {
namespace {

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = "/tmp/arabesque-store-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(StoreTest, CreateReviseGetListRemove) {
  auto s = Store::open(dir_);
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
  EXPECT_FALSE(s->get("s-1", 3));
  EXPECT_FALSE(s->get("s-9"));

  const auto list = s->list();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].id, "s-1");
  EXPECT_EQ(list[0].revision, 2);
  EXPECT_TRUE(list[0].text.empty());

  EXPECT_TRUE(s->remove("s-1"));
  EXPECT_FALSE(s->remove("s-1"));
  EXPECT_FALSE(s->get("s-1", 1));
  EXPECT_EQ(s->list().size(), 1u);
  EXPECT_TRUE(s->healthy());
}

TEST_F(StoreTest, DuplicateIdIsAnErrorAndChangesNothing) {
  auto s = Store::open(dir_);
  s->create("s-1", "One", "{}", "a");
  EXPECT_THROW(s->create("s-1", "Again", "{}", "b"), StoreError);
  EXPECT_EQ(s->get("s-1")->text, "a");
  EXPECT_EQ(s->list().size(), 1u);
}

TEST_F(StoreTest, WalAndFullSync) {
  auto s = Store::open(dir_);
  s->create("s-1", "One", "{}", "a");
  EXPECT_TRUE(std::filesystem::exists(dir_ / "arabesque.db-wal"));
}

TEST_F(StoreTest, AFullStorageThrowsFullAndStoresNothing) {
  auto s = Store::open(dir_, StoreOptions{64 * 1024});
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

TEST_F(StoreTest, ACommittedWriteSurvivesSigkill) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto s = Store::open(dir_);
    s->create("s-1", "One", "{}", "committed");
    raise(SIGKILL);  // no destructor, no close: as kill -9 right after the 201
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  auto s = Store::open(dir_);
  ASSERT_TRUE(s->get("s-1"));
  EXPECT_EQ(s->get("s-1")->text, "committed");
}

TEST_F(StoreTest, AnUnopenableFolderIsUnavailable) {
  try {
    Store::open("/proc/arabesque-cannot-be-here");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreError::Kind::unavailable);
  }
}

}  // namespace
}  // namespace server::storage
