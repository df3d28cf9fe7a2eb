#include "server/ws/send_batch.hpp"

#include <sys/socket.h>

#include <cerrno>
#include <cstdlib>
#include <algorithm>
#include <cstring>
#include <span>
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
  struct Send {
    Client* client;
    int fd;
    std::span<const std::uint8_t> bytes;
  };
  io_uring ring{};
  std::vector<Send> sends;    // by user_data, since the last submit
  std::vector<Send> handing;  // the sends whose results submit() hands on
  std::vector<long> results;  // per send of `handing`
  std::vector<char> done;     // per send of `handing`: its completion was seen
};
#else
struct SendBatch::Ring {};
#endif

namespace {
// A non-blocking send() of the whole span: what the kernel takes at once, or -errno (-EAGAIN
// when it takes nothing), as a send of the ring reports it.
long send_now(int fd, std::span<const std::uint8_t> bytes) {
  for (;;) {
    const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n >= 0) return static_cast<long>(n);
    if (errno != EINTR) return -static_cast<long>(errno);
  }
}
}  // namespace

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
  r->sends.reserve(kRingEntries);
  r->handing.reserve(kRingEntries);
  r->results.reserve(kRingEntries);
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
    if (!ring_) return c->on_sent(send_now(fd, bytes));  // that submission discarded the ring
    sqe = io_uring_get_sqe(&ring_->ring);
  }
  io_uring_prep_send(sqe, fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  io_uring_sqe_set_data64(sqe, ring_->sends.size());
  ring_->sends.push_back({c, fd, bytes});
#else
  (void)c;
  (void)fd;
  (void)bytes;
#endif
}

// Every send added since the last submit gets exactly one result, and its bytes go to the kernel
// at most once: the sends the ring took are reported from their completions; the ones it did not
// take (a refused or short submission) are sent with send() here, as the socket would have sent
// them without the batch. Only a send the ring took whose completion never comes is reported as
// failed (-EIO), which closes that socket: a MSG_DONTWAIT send completes inside the submission,
// so that would be a kernel that breaks the ring's contract. After any of these the ring is
// discarded before anything else is sent (nothing left in its queue can go out later) and this
// thread sends on its own from then on.
void SendBatch::submit() {
#ifdef ARABESQUE_HAVE_LIBURING
  Ring& ring = *ring_;
  if (ring.sends.empty()) return;
  const unsigned n = static_cast<unsigned>(ring.sends.size());
  int r;
  do r = io_uring_submit_and_wait(&ring.ring, n);
  while (r == -EINTR);  // interrupted before anything was submitted (else r counts them)
  // the kernel takes a submission's entries in order: the first `taken` are in the ring
  const unsigned taken = r < 0 ? 0u : std::min(static_cast<unsigned>(r), n);
  ring.handing.swap(ring.sends);  // sends added by the clients' handlers go to the next submit
  ring.sends.clear();
  ring.results.assign(n, -EIO);
  ring.done.assign(n, 0);
  unsigned seen = 0;
  auto reap = [&] {
    io_uring_cqe* cqe;
    unsigned head, count = 0;
    io_uring_for_each_cqe(&ring.ring, head, cqe) {
      const auto i = static_cast<std::size_t>(cqe->user_data);
      if (i < taken && !ring.done[i]) {
        ring.done[i] = 1;
        ring.results[i] = cqe->res;
        ++seen;
      }
      ++count;
    }
    io_uring_cq_advance(&ring.ring, count);
  };
  reap();
  // completions of taken sends that were not in yet (the wait was cut short): a bounded wait
  for (int tries = 0; seen < taken && tries < 100; ++tries) {
    __kernel_timespec ts{0, 1'000'000};  // 1 ms
    io_uring_cqe* cqe;
    io_uring_wait_cqe_timeout(&ring.ring, &cqe, &ts);
    reap();
  }
  const bool intact = taken == n && seen == taken;
  if (!intact) {
    io_uring_queue_exit(&ring.ring);
    ring_ = nullptr;
    collecting_ = false;
  }
  for (unsigned i = taken; i < n; ++i)
    ring.results[i] = send_now(ring.handing[i].fd, ring.handing[i].bytes);
  std::vector<Ring::Send> handing = std::move(ring.handing);
  std::vector<long> results = std::move(ring.results);
  if (!intact) delete &ring;
  for (unsigned i = 0; i < n; ++i) handing[i].client->on_sent(results[i]);
  if (ring_) {  // keep the vectors' capacity for the next tick
    handing.clear();
    ring_->handing = std::move(handing);
    results.clear();
    ring_->results = std::move(results);
  }
#endif
}

void SendBatch::flush() {
  collecting_ = false;
  if (ring_) submit();
}

}  // namespace server::ws
