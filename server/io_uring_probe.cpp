// Configure-time probe (server/CMakeLists.txt, ARABESQUE_IO_URING=AUTO): exits 0 when this
// machine lets a process open an io_uring of the size asio asks for (16384 entries), 1 when the
// kernel, a sysctl (kernel.io_uring_disabled) or a seccomp profile refuses it.
#include <liburing.h>

int main() {
  io_uring ring;
  if (io_uring_queue_init(16384, &ring, 0) < 0) return 1;
  io_uring_queue_exit(&ring);
  return 0;
}
