// The service's I/O threads: one io_context per thread (a "shard"), each run by exactly one
// thread. Everything bound to one shard's executor (a connection's socket, a room's timer)
// therefore runs serialized on that thread without locks; a room and its sockets share one
// shard, so the room hands its frame to each socket directly (server/rooms/room.hpp).
//
// Contract: the contexts exist from construction to destruction; next() and stop() may be
// called from any thread; run() blocks until stop() and every thread has ended. After run()
// returned, shutdown() destroys every handler still queued or pending on any shard (and so the
// connections those handlers keep alive) while the caller's objects still exist; the contexts
// themselves stay valid until the pool is destroyed.
#pragma once

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include <atomic>
#include <cstddef>
#include <memory>
#include <vector>

namespace server {

class IoPool {
 public:
  // 1..64 shards, each with its own epoll instance. Throws std::system_error when an event
  // loop cannot be opened (out of file descriptors).
  explicit IoPool(std::size_t threads);
  static constexpr const char* backend() { return "epoll"; }
  std::size_t size() const { return contexts_.size(); }
  boost::asio::io_context& context(std::size_t shard) { return *contexts_[shard]; }
  // The shard for a new connection, round robin.
  boost::asio::io_context& next();
  // The shard for a new room: round robin over rooms alone, so rooms spread evenly whatever
  // the connections did.
  std::size_t next_room_index();
  // Runs shard 0 on the calling thread and every other shard on a thread of its own.
  void run();
  void stop();
  void shutdown();

 private:
  // An io_context whose shutdown (destroy the pending handlers, keep the services) is public.
  struct Shard : boost::asio::io_context {
    Shard() : boost::asio::io_context(1) {}  // hint 1: one thread runs it
    using boost::asio::execution_context::shutdown;
  };
  using Guard = boost::asio::executor_work_guard<boost::asio::io_context::executor_type>;
  std::vector<std::unique_ptr<Shard>> contexts_;
  std::vector<Guard> guards_;  // keep a shard running while it has nothing to do
  std::atomic<std::size_t> next_{0};
  std::atomic<std::size_t> next_room_{0};
};

}  // namespace server
