// The frame sends of one room tick in one kernel submission (README, issue 18 §2): one per room
// tick (at most kMaxClientsPerRoom sends), not one per shard and tick, so that nothing waits in
// the batch beyond the handler that filled it. While Room::tick hands its frame to the members
// (between begin() and flush()), a socket that would send() its frame at once adds the send here
// instead; flush() submits every send of the tick with one io_uring_enter and hands each socket
// its result.
//
// Contract:
//  - One batch per thread (local()); begin(), add() and flush() on that thread, flush() before
//    the handler that called begin() returns, so every Client added is alive at flush().
//  - The ring holds nothing between two flushes: each send is MSG_DONTWAIT and flush() waits for
//    all of their completions inside the one io_uring_enter (io_uring_submit_and_wait), so a send
//    reports what the kernel took at once (the byte count, or -EAGAIN, or -errno), exactly as a
//    non-blocking send() would; the socket itself stays asio's (epoll) for everything else.
//  - Off where io_uring is refused: built without liburing, io_uring_setup refused by the kernel
//    or a seccomp policy, or ARABESQUE_IO_URING=0 in the environment. Then collecting() is false
//    and the sockets send() at once (server/ws/session.cpp). mode() says which, for the log.
//  - A send never costs its socket because of the ring: a thread whose ring refuses a
//    submission or takes only part of it sends the rest with send() (their bytes never went to
//    the ring), discards the ring and sends on its own from then on. Only a send the ring took
//    and never completed is reported as failed (send_batch.cpp, submit()).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace server::ws {

class SendBatch {
 public:
  struct Client {
    // `result`: bytes the kernel took (possibly fewer than given), or a negative errno.
    virtual void on_sent(long result) = 0;

   protected:
    ~Client() = default;
  };

  static SendBatch& local();
  // "io_uring" or "send() per socket (...why)"; the first call decides for the process.
  static std::string mode();

  bool enabled() const noexcept { return ring_ != nullptr; }
  bool collecting() const noexcept { return collecting_; }
  void begin() noexcept { collecting_ = enabled(); }
  // `bytes` must stay valid until flush() returns.
  void add(Client* c, int fd, std::span<const std::uint8_t> bytes);
  void flush();  // also ends the collection

  ~SendBatch();

 private:
  SendBatch();
  struct Ring;
  void submit();
  Ring* ring_ = nullptr;
  bool collecting_ = false;
};

}  // namespace server::ws
