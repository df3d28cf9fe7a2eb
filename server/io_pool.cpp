#include "server/io_pool.hpp"

#include <boost/asio/steady_timer.hpp>

#include <thread>

namespace server {

IoPool::IoPool(std::size_t threads) {
  if (threads == 0) threads = 1;
  for (std::size_t i = 0; i < threads; ++i) {
    contexts_.push_back(std::make_unique<Shard>());
    // an I/O object opens the event loop (its epoll instance) now, so a host that
    // refuses it fails here, at start-up, with the error in hand
    boost::asio::steady_timer opens_the_loop(*contexts_.back());
    guards_.push_back(boost::asio::make_work_guard(*contexts_.back()));
  }
}

boost::asio::io_context& IoPool::next() {
  return *contexts_[next_.fetch_add(1, std::memory_order_relaxed) % contexts_.size()];
}

std::size_t IoPool::next_room_index() {
  return next_room_.fetch_add(1, std::memory_order_relaxed) % contexts_.size();
}

void IoPool::run() {
  std::vector<std::thread> threads;
  for (std::size_t i = 1; i < contexts_.size(); ++i)
    threads.emplace_back([c = contexts_[i].get()] { c->run(); });
  contexts_[0]->run();
  for (auto& t : threads) t.join();
}

void IoPool::stop() {
  for (auto& c : contexts_) c->stop();
}

void IoPool::shutdown() {
  guards_.clear();
  // A destroyed handler may post to another shard (a WebSocket leaving its room): the second
  // round destroys what the first one posted, while every service still exists.
  for (int round = 0; round < 2; ++round)
    for (auto& c : contexts_) c->shutdown();
}

}  // namespace server
