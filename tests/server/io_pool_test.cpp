#include "server/io_pool.hpp"

#include <gtest/gtest.h>

#include <boost/asio/post.hpp>

#include <atomic>
#include <filesystem>
#include <string>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

namespace server {
namespace {

namespace net = boost::asio;

// The kernel objects this process holds open, by kind ("anon_inode:[eventpoll]", ...).
int open_files_of_kind(const std::string& kind) {
  int n = 0;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const auto target = std::filesystem::read_symlink(fd.path(), ec);
    if (!ec && target.string().find(kind) != std::string::npos) ++n;
  }
  return n;
}

// Each shard really opens its own epoll instance when the pool is made.
TEST(IoPool, EachShardOpensItsOwnEventLoop) {
  EXPECT_STREQ(IoPool::backend(), "epoll");
  const std::string kind = "[eventpoll]";
  const int before = open_files_of_kind(kind);
  {
    IoPool pool(3);
    EXPECT_EQ(open_files_of_kind(kind), before + 3);
  }
  EXPECT_EQ(open_files_of_kind(kind), before);
}

TEST(IoPool, NextGoesRoundRobinOverEveryShard) {
  IoPool pool(3);
  ASSERT_EQ(pool.size(), 3u);
  std::vector<const net::io_context*> seen;
  for (int i = 0; i < 6; ++i) seen.push_back(&pool.next());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(seen[static_cast<std::size_t>(i)], &pool.context(static_cast<std::size_t>(i)));
    EXPECT_EQ(seen[static_cast<std::size_t>(i + 3)], seen[static_cast<std::size_t>(i)]);
  }
}

TEST(IoPool, RoomsGoRoundRobinWhateverTheConnectionsDid) {
  IoPool pool(2);
  EXPECT_EQ(pool.next_room_index(), 0u);
  pool.next();
  pool.next();
  pool.next();
  EXPECT_EQ(pool.next_room_index(), 1u);
  EXPECT_EQ(pool.next_room_index(), 0u);
}

TEST(IoPool, ZeroThreadsMeansOne) { EXPECT_EQ(IoPool(0).size(), 1u); }

// Each shard runs on one thread of its own: handlers of one shard always see the same thread,
// different shards different threads; run() returns after stop().
TEST(IoPool, EachShardIsOneThreadAndRunReturnsAfterStop) {
  IoPool pool(2);
  std::mutex mu;
  std::vector<std::set<std::thread::id>> threads(2);
  std::atomic<int> done{0};
  constexpr int kPerShard = 200;
  for (std::size_t s = 0; s < 2; ++s)
    for (int i = 0; i < kPerShard; ++i)
      net::post(pool.context(s), [&, s] {
        {
          std::lock_guard lock(mu);
          threads[s].insert(std::this_thread::get_id());
        }
        if (++done == 2 * kPerShard) pool.stop();
      });
  pool.run();  // shard 0 on this thread
  EXPECT_EQ(done.load(), 2 * kPerShard);
  ASSERT_EQ(threads[0].size(), 1u);
  ASSERT_EQ(threads[1].size(), 1u);
  EXPECT_EQ(*threads[0].begin(), std::this_thread::get_id());
  EXPECT_NE(*threads[0].begin(), *threads[1].begin());
}

// An idle shard keeps running (it is not out of work) until stop().
TEST(IoPool, AnIdleShardWaitsForWork) {
  IoPool pool(2);
  std::atomic<bool> ran{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    net::post(pool.context(1), [&] {
      ran = true;
      pool.stop();
    });
  });
  pool.run();
  stopper.join();
  EXPECT_TRUE(ran.load());
}

}  // namespace
}  // namespace server
