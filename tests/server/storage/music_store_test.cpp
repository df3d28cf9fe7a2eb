// The music block of Store (server/storage/store.hpp), against both implementations (a real
// SQLite file in a temporary folder, a fresh database of the throwaway PostgreSQL cluster), then
// SQLite's quota.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>

#include "server/storage/pg_store.hpp"
#include "server/storage/sqlite_store.hpp"
#include "tests/server/support/pg_cluster.hpp"
#include "tests/server/storage/both_stores.hpp"

namespace server::storage {
namespace {

using test_server::PgCluster;

class MusicStore : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = "/tmp/arabesque-music-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

class MusicContract : public BothStores {};

INSTANTIATE_TEST_SUITE_P(Stores, MusicContract, ::testing::Values("sqlite", "postgresql"),
                         [](const auto& p) { return p.param; });

std::string pattern(std::size_t n) {
  std::string s(n, '\0');
  for (std::size_t i = 0; i < n; ++i) s[i] = static_cast<char>((i * 131 + i / 251) & 0xff);
  return s;
}

TEST_P(MusicContract, PutMetaReadRangesReplaceRemove) {
  auto s = open();
  s->create("s-1", "One", "{}", "bmn 1\n");
  EXPECT_FALSE(s->music_meta("s-1"));
  EXPECT_FALSE(s->read_music("s-1", 0, 10));
  const std::string bytes = pattern(3u << 20);  // 3 MiB: many overflow pages
  ASSERT_TRUE(s->put_music("s-1", "audio/wav", bytes, "abc"));
  const auto m = s->music_meta("s-1");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->content_type, "audio/wav");
  EXPECT_EQ(m->size, bytes.size());
  EXPECT_EQ(m->sha256, "abc");
  EXPECT_GT(m->created_us, 0);
  EXPECT_EQ(*s->read_music("s-1", 0, bytes.size()), bytes);
  EXPECT_EQ(*s->read_music("s-1", 2'000'001, 777), bytes.substr(2'000'001, 777));
  EXPECT_EQ(*s->read_music("s-1", bytes.size() - 5, 100), bytes.substr(bytes.size() - 5));
  EXPECT_EQ(*s->read_music("s-1", bytes.size() + 9, 100), "");
  ASSERT_TRUE(s->put_music("s-1", "audio/ogg", "OggS", "def"));
  EXPECT_EQ(s->music_meta("s-1")->size, 4u);
  EXPECT_EQ(*s->read_music("s-1", 0, 100), "OggS");
  EXPECT_TRUE(s->remove_music("s-1"));
  EXPECT_FALSE(s->remove_music("s-1"));
  EXPECT_FALSE(s->music_meta("s-1"));
}

TEST_P(MusicContract, NoScoreNoMusicAndTheMusicGoesWithItsScore) {
  auto s = open();
  EXPECT_FALSE(s->put_music("nope", "audio/wav", "RIFF", "x"));
  EXPECT_FALSE(s->music_meta("nope"));
  s->create("s-1", "One", "{}", "bmn 1\n");
  ASSERT_TRUE(s->put_music("s-1", "audio/wav", "RIFF....WAVE", "x"));
  ASSERT_TRUE(s->remove("s-1"));
  EXPECT_FALSE(s->music_meta("s-1"));  // the music table's row went with the score
  s->create("s-1", "One again", "{}", "bmn 1\n");
  EXPECT_FALSE(s->music_meta("s-1"));
}

TEST_F(MusicStore, MusicPastTheQuotaIsFullAndStoresNothing) {
  auto s = SqliteStore::open(dir_, StoreOptions{4u << 20});  // 4 MiB for the database and its WAL
  s->create("s-1", "One", "{}", "bmn 1\n");
  ASSERT_TRUE(s->put_music("s-1", "audio/wav", pattern(1000), "small"));
  try {
    s->put_music("s-1", "audio/wav", pattern(3u << 20), "big");
    FAIL() << "a recording past the quota was stored";
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreError::Kind::full) << e.what();
  }
  EXPECT_EQ(s->music_meta("s-1")->sha256, "small");  // the old one is intact
  EXPECT_EQ(*s->read_music("s-1", 0, 5000), pattern(1000));
}

TEST_P(MusicContract, ACommittedRecordingIsThereAfterReopening) {
  {
    auto s = open();
    s->create("s-1", "One", "{}", "bmn 1\n");
    ASSERT_TRUE(s->put_music("s-1", "audio/flac", pattern(100000), "h"));
  }
  auto s = open();
  EXPECT_EQ(*s->read_music("s-1", 0, 100000), pattern(100000));
}

}  // namespace
}  // namespace server::storage
