#include "server/server.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/websocket.hpp>

#include <sys/resource.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <optional>
#include <thread>
#include <vector>

#include "server/config.hpp"
#include "server/http/listener.hpp"
#include "server/http/session.hpp"
#include "server/io_pool.hpp"
#include "server/rooms/registry.hpp"
#include "server/rooms/room.hpp"
#include "server/service.hpp"
#include "server/scale_out.hpp"
#include "server/storage/pg_rooms.hpp"
#include "server/storage/pg_store.hpp"
#include "server/storage/sqlite_store.hpp"
#include "server/ws/send_batch.hpp"

namespace server {

namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

constexpr std::chrono::seconds kDrainTimeout{5};
constexpr int kWorkerThreads = 2;

// The open files the service's limits can use: every HTTP connection and reserve place, every
// room socket (kMaxRooms rooms of `room_capacity`), and a margin for the database, the event
// loops and the viewer's files.
rlim_t files_needed(std::size_t room_capacity) {
  return http::kMaxConnections + http::kReserveConnections + rooms::kMaxRooms * room_capacity +
         64;
}

// Raises the soft open-files limit towards files_needed() (up to the hard limit); a warning when
// it stays below.
void raise_open_files_limit(std::size_t room_capacity) {
  const rlim_t needed = files_needed(room_capacity);
  rlimit l{};
  if (getrlimit(RLIMIT_NOFILE, &l) != 0) return;
  if (l.rlim_cur < needed) {
    rlimit want = l;
    want.rlim_cur = l.rlim_max == RLIM_INFINITY ? needed : std::min(needed, l.rlim_max);
    if (setrlimit(RLIMIT_NOFILE, &want) == 0) l = want;
  }
  if (l.rlim_cur < needed)
    std::cerr << "arabesque serve: warning: the open-files limit is " << l.rlim_cur
              << "; the service's limits need " << needed << " (" << http::kMaxConnections
              << " HTTP connections + " << http::kReserveConnections << " reserve, "
              << rooms::kMaxRooms * room_capacity
              << " room sockets, 64 more): past it new connections wait (raise LimitNOFILE or "
                 "ulimit -n)"
              << std::endl;
}

}  // namespace

int serve(int argc, char** argv, int first) {
  Config config = parse_config(argc, argv, first, [](const char* n) { return std::getenv(n); });
  if (config.help) {
    std::cout << kServeUsage;
    return 0;
  }
  if (!config.error.empty()) {
    std::cerr << "arabesque serve: " << config.error << "\n" << kServeUsage;
    return 2;
  }
  std::signal(SIGPIPE, SIG_IGN);
  raise_open_files_limit(config.room_capacity);

  std::unique_ptr<storage::Store> store;
  try {
    if (config.store.empty())
      store = storage::SqliteStore::open(config.data_dir,
                                         storage::StoreOptions{config.max_db_bytes});
    else
      store = storage::PgStore::open(config.store);
  } catch (const storage::StoreError& e) {
    std::cerr << "arabesque serve: cannot open the database "
              << (config.store.empty() ? "in " + config.data_dir
                                       : storage::PgStore::redact(config.store))
              << ": " << e.what() << "\n";
    return 1;
  }

  std::optional<IoPool> pool_storage;
  try {
    pool_storage.emplace(static_cast<std::size_t>(config.threads));
  } catch (const std::exception& e) {
    std::cerr << "arabesque serve: cannot open the " << IoPool::backend() << " event loop: "
              << e.what() << "\n";
    return 1;
  }
  IoPool& pool = *pool_storage;
  net::io_context& ioc = pool.context(0);  // signals, the drain and the acceptor
  // signals first, so that a signal during start-up is not lost
  net::signal_set signals(ioc, SIGINT, SIGTERM);
  std::shared_ptr<const engine::avatar::Rig> avatar;
  std::string avatar_glb;
  if (!config.avatar.empty()) {
    engine::avatar::RigLoad r = engine::avatar::load_rig(config.avatar);
    if (!r.rig) {
      std::cerr << "arabesque serve: cannot use the avatar: " << r.error << "\n";
      return 1;
    }
    for (const auto& w : r.rig->warnings)
      std::cerr << "arabesque serve: avatar " << config.avatar << ": " << w << "\n";
    const auto bytes = engine::avatar::write_rig_glb(r.rig->model);
    if (bytes.empty()) {
      std::cerr << "arabesque serve: cannot use the avatar " << config.avatar
                << ": the GLB writer failed\n";
      return 1;
    }
    avatar_glb.assign(bytes.begin(), bytes.end());
    avatar = std::make_shared<const engine::avatar::Rig>(std::move(*r.rig));
  }
  Service service(config, std::move(store), pool);
  service.avatar = std::move(avatar);
  service.avatar_glb = std::move(avatar_glb);
  if (!config.store.empty()) {
    // the shared mode: rooms live in their rows, every instance hears their changes
    service.scale_out =
        std::make_unique<ScaleOut>(service, std::make_unique<storage::PgRooms>(config.store));
    service.scale_out->listen();
  }
  load_bundled(service);
  // Lifetimes: a pending handler on a shard or on the worker pool may hold the last reference
  // to a connection, whose destructor uses `connections` and `service`; so both are declared
  // before the worker pool, and every handler is destroyed (work.join, pool.shutdown) before
  // either of them.
  http::Connections connections;
  net::thread_pool work(kWorkerThreads);
  auto listener = std::make_shared<http::Listener>(pool, service, work, connections);
  tcp::endpoint ep;
  try {
    ep = listener->open(config.host, config.port);
  } catch (const std::exception& e) {
    std::cerr << "arabesque serve: cannot listen on " << config.host << ":" << config.port << ": "
              << e.what() << "\n";
    return 1;
  }
  listener->accept();
  std::size_t scores_stored = 0;
  try {
    scores_stored = service.store->list().size();
  } catch (const storage::StoreError& e) {
    std::cerr << "arabesque serve: cannot list the stored scores: " << e.what() << std::endl;
    return 1;
  }
  const std::string shown =
      ep.address().is_v6() ? "[" + ep.address().to_string() + "]" : ep.address().to_string();
  std::cerr << "arabesque serve: room frames written with " << ws::SendBatch::mode() << std::endl;
  std::cerr << "arabesque serve: listening on http://" << shown << ":" << ep.port() << " (data "
            << (config.store.empty() ? config.data_dir : service.store->where()) << ", " << scores_stored
            << (scores_stored == 1 ? " score" : " scores")
            << (config.token.empty() ? ", no access token" : ", access token")
            << ", " << pool.size() << (pool.size() == 1 ? " I/O thread on " : " I/O threads on ")
            << IoPool::backend() << ")" << std::endl;

  net::steady_timer drain_timer(ioc);
  std::function<void()> drain_check;
  signals.async_wait([&](const boost::system::error_code& ec, int sig) {
    if (ec) return;
    std::cerr << "arabesque serve: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ": draining"
              << std::endl;
    service.draining = true;
    listener->stop();
    connections.drain_all();
    service.rooms.close_all(
        static_cast<std::uint16_t>(boost::beast::websocket::close_code::going_away));
    // stop once every connection is gone, or after kDrainTimeout whatever remains
    const auto deadline = std::chrono::steady_clock::now() + kDrainTimeout;
    std::function<void()> check = [&, deadline] {
      if ((service.metrics.sockets == 0 && connections.size() == 0) ||
          std::chrono::steady_clock::now() >= deadline)
        return pool.stop();
      drain_timer.expires_after(std::chrono::milliseconds(20));
      drain_timer.async_wait([&](const boost::system::error_code& tec) {
        if (!tec) drain_check();
      });
    };
    drain_check = std::move(check);
    drain_check();
  });

  pool.run();
  work.stop();  // requests not started yet are dropped with their connections
  work.join();
  if (service.scale_out) service.scale_out->stop();  // no announcement reaches a room after it
  pool.shutdown();
  std::cerr << "arabesque serve: stopped" << std::endl;
  return 0;
}

}  // namespace server
