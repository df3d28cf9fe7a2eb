#include "server/ws/send_batch.hpp"

#include <sys/socket.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#ifdef ARABESQUE_HAVE_LIBURING
#include <liburing.h>
#endif

namespace server::ws {

namespace {
constexpr unsigned kRingEntries = 256;  // sends per submission; more in one tick submit twice

std::once_flag g_mode_once;
std::string g_mode;
bool g_uring_allowed = false;

void decide_mode() {
  std::call_once(g_mode_once, [] {
#ifdef ARABESQUE_HAVE_LIBURING
    const char* env = std::getenv("ARABESQUE_IO_URING");
    if (env && std::strcmp(env, "0") == 0) {
      g_mode = "send() per socket (ARABESQUE_IO_URING=0)";
      return;
    }
    io_uring probe;
    const int r = io_uring_queue_init(4, &probe, 0);
    if (r != 0) {
      g_mode = std::string("send() per socket (io_uring refused: ") + std::strerror(-r) + ")";
      return;
    }
    io_uring_queue_exit(&probe);
    g_uring_allowed = true;
    g_mode = "io_uring, one submission per room tick";
#else
    g_mode = "send() per socket (built without liburing)";
#endif
  });
}
}  // namespace

#ifdef ARABESQUE_HAVE_LIBURING
struct SendBatch::Ring {
  io_uring ring{};
  std::vector<Client*> clients;  // by user_data, since the last submit
  std::vector<char> done;        // per client: its completion was handed on
};
#else
struct SendBatch::Ring {};
#endif

std::string SendBatch::mode() {
  decide_mode();
  return g_mode;
}

SendBatch& SendBatch::local() {
  thread_local SendBatch batch;
  return batch;
}

SendBatch::SendBatch() {
  decide_mode();
#ifdef ARABESQUE_HAVE_LIBURING
  if (!g_uring_allowed) return;
  auto* r = new Ring;
  if (io_uring_queue_init(kRingEntries, &r->ring, 0) != 0) {
    delete r;
    return;
  }
  r->clients.reserve(kRingEntries);
  r->done.reserve(kRingEntries);
  ring_ = r;
#endif
}

SendBatch::~SendBatch() {
#ifdef ARABESQUE_HAVE_LIBURING
  if (ring_) {
    io_uring_queue_exit(&ring_->ring);
    delete ring_;
  }
#endif
}

void SendBatch::add(Client* c, int fd, std::span<const std::uint8_t> bytes) {
#ifdef ARABESQUE_HAVE_LIBURING
  io_uring_sqe* sqe = io_uring_get_sqe(&ring_->ring);
  if (!sqe) {  // the ring is full: submit what it holds first
    submit();
    sqe = io_uring_get_sqe(&ring_->ring);
  }
  io_uring_prep_send(sqe, fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  io_uring_sqe_set_data64(sqe, ring_->clients.size());
  ring_->clients.push_back(c);
#else
  (void)c;
  (void)fd;
  (void)bytes;
#endif
}

void SendBatch::submit() {
#ifdef ARABESQUE_HAVE_LIBURING
  auto& clients = ring_->clients;
  if (clients.empty()) return;
  const unsigned n = static_cast<unsigned>(clients.size());
  int r;
  do r = io_uring_submit_and_wait(&ring_->ring, n);
  while (r == -EINTR);
  // every send completed inside the call (MSG_DONTWAIT); a refused submission fails them all
  auto& done = ring_->done;
  done.assign(n, 0);
  io_uring_cqe* cqe;
  unsigned head, seen = 0;
  io_uring_for_each_cqe(&ring_->ring, head, cqe) {
    const auto i = static_cast<std::size_t>(cqe->user_data);
    if (i < n && !done[i]) {
      done[i] = 1;
      clients[i]->on_sent(cqe->res);
    }
    ++seen;
  }
  io_uring_cq_advance(&ring_->ring, seen);
  for (unsigned i = 0; i < n; ++i)
    if (!done[i]) clients[i]->on_sent(r < 0 ? r : -EIO);
  clients.clear();
  if (r < 0 || static_cast<unsigned>(r) < n || seen < n) {
    // the ring refused or lost part of a submission: nothing of it may be sent later (a socket
    // may close and its descriptor be reused), so this thread sends on its own from now on
    io_uring_queue_exit(&ring_->ring);
    delete ring_;
    ring_ = nullptr;
  }
#endif
}

void SendBatch::flush() {
  collecting_ = false;
  if (ring_) submit();
}

}  // namespace server::ws
