// The avatars block of Store (server/storage/store.hpp), against both implementations (a real
// SQLite file in a temporary folder, a fresh database of the throwaway PostgreSQL cluster):
// create, list, read, remove, a second create of an id, reopening.
#include <gtest/gtest.h>

#include <string>

#include "tests/server/storage/both_stores.hpp"

namespace server::storage {
namespace {

class AvatarContract : public BothStores {};

INSTANTIATE_TEST_SUITE_P(Stores, AvatarContract, ::testing::Values("sqlite", "postgresql"),
                         [](const auto& p) { return p.param; });

// Bytes with every value, NULs included (a GLB is binary).
std::string pattern(std::size_t n) {
  std::string s(n, '\0');
  for (std::size_t i = 0; i < n; ++i) s[i] = static_cast<char>((i * 131 + i / 251) & 0xff);
  return s;
}

AvatarMeta meta(const std::string& id, const std::string& name) {
  AvatarMeta m;
  m.id = id;
  m.name = name;
  m.summary = R"({"bones":"unreal"})";
  m.sha256 = "sha-of-" + id;
  return m;
}

TEST_P(AvatarContract, CreateListReadRemoveAndReopen) {
  const std::string one = pattern(2u << 20), two = pattern(1000);
  {
    auto s = open();
    EXPECT_TRUE(s->list_avatars().empty());
    EXPECT_FALSE(s->avatar_meta("a-1"));
    EXPECT_FALSE(s->read_avatar("a-1"));
    const AvatarMeta a = s->create_avatar(meta("a-1", "One"), one);
    EXPECT_EQ(a.size, one.size());
    EXPECT_GT(a.created_us, 0);
    s->create_avatar(meta("a-2", "Two"), two);
    const auto m = s->avatar_meta("a-1");
    ASSERT_TRUE(m);
    EXPECT_EQ(m->name, "One");
    EXPECT_EQ(m->summary, R"({"bones":"unreal"})");
    EXPECT_EQ(m->sha256, "sha-of-a-1");
    EXPECT_EQ(m->size, one.size());
    EXPECT_EQ(m->created_us, a.created_us);
    EXPECT_EQ(*s->read_avatar("a-1"), one);
    // the same id again is refused and changes nothing
    EXPECT_THROW(s->create_avatar(meta("a-1", "Again"), two), StoreError);
    EXPECT_EQ(s->avatar_meta("a-1")->name, "One");
  }
  auto s = open();  // what was returned is stored
  const auto all = s->list_avatars();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, "a-1");
  EXPECT_EQ(all[1].id, "a-2");
  EXPECT_EQ(*s->read_avatar("a-2"), two);
  EXPECT_TRUE(s->remove_avatar("a-1"));
  EXPECT_FALSE(s->remove_avatar("a-1"));
  EXPECT_FALSE(s->read_avatar("a-1"));
  ASSERT_EQ(s->list_avatars().size(), 1u);
}

}  // namespace
}  // namespace server::storage
