// The service's I/O threads: one io_context per thread (a "shard"), each run by exactly one
// thread. Everything bound to one shard's executor (a connection's socket, a room's timer)
// therefore runs serialized on that thread without locks; a room and its sockets share one
// shard, so the room hands its frame to each socket directly (server/rooms/room.hpp).
//
// Contract: the contexts exist from construction to destruction; next() and stop() may be
// called from any thread; run() blocks until stop() and every thread has ended.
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
  // 1..64 shards. Throws std::system_error when the event loop cannot be opened (an io_uring
  // build on a host that forbids io_uring).
  explicit IoPool(std::size_t threads);
  // The event loop this program was built with (server/CMakeLists.txt, ARABESQUE_IO_URING).
#if defined(BOOST_ASIO_HAS_IO_URING_AS_DEFAULT)
  static constexpr bool kIoUring = true;
#else
  static constexpr bool kIoUring = false;
#endif
  static constexpr const char* backend() { return kIoUring ? "io_uring" : "epoll"; }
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

 private:
  using Guard = boost::asio::executor_work_guard<boost::asio::io_context::executor_type>;
  std::vector<std::unique_ptr<boost::asio::io_context>> contexts_;
  std::vector<Guard> guards_;  // keep a shard running while it has nothing to do
  std::atomic<std::size_t> next_{0};
  std::atomic<std::size_t> next_room_{0};
};

}  // namespace server
