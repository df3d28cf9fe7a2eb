// What the PostgreSQL parts (PgStore, PgRooms) share: one libpq connection that reconnects,
// statements with text parameters, transactions, and the mapping of failures to StoreError
// (see pg_store.hpp for the contract).
#pragma once

#include <libpq-fe.h>

#include <atomic>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <string>

#include "server/storage/store.hpp"

namespace server::storage::pg {

using Result = std::unique_ptr<PGresult, decltype(&PQclear)>;

// A connection found lost; `committing`: the loss happened while COMMIT was in flight.
struct Lost : StoreError {
  Lost(const std::string& what, bool during_commit)
      : StoreError(Kind::unavailable, what), committing(during_commit) {}
  bool committing;
};

std::string trimmed(const char* s);
// Throws the StoreError for a failed statement (res may be null).
[[noreturn]] void fail(PGconn* c, PGresult* res, const std::string& what, bool committing);
// One statement with text parameters (nullptr: SQL NULL); throws unless it succeeded.
Result run(PGconn* c, const char* sql, std::initializer_list<const std::string*> params = {},
           bool committing = false);
std::string text(const Result& r, int row, int col);
std::int64_t integer(const Result& r, int row, int col);
// A new connection to `uri` (connect_timeout 2 unless the URI sets one); throws unavailable
// naming `where`.
PGconn* connect(const std::string& uri, const std::string& where);

// BEGIN ... COMMIT, rolled back unless commit() ran.
class Transaction {
 public:
  explicit Transaction(PGconn* c) : c_(c) { run(c, "BEGIN"); }
  ~Transaction() {
    if (!done_ && PQstatus(c_) == CONNECTION_OK) PQclear(PQexec(c_, "ROLLBACK"));
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    run(c_, "COMMIT", {}, true);
    done_ = true;
  }

 private:
  PGconn* c_;
  bool done_ = false;
};

// One connection used under a mutex. guarded(f) connects first when there is no good
// connection, runs f(conn) and retries it once on a new connection when the old one was found
// lost before a COMMIT was sent. `healthy` holds what the last use found.
class Connection {
 public:
  Connection(std::string uri, std::string where) : uri_(std::move(uri)), where_(std::move(where)) {}
  ~Connection() { drop(); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  template <class F>
  auto guarded(F&& f) {
    std::lock_guard lock(mu_);
    for (int attempt = 0;; ++attempt) {
      try {
        ensure();
      } catch (const StoreError&) {
        healthy = false;
        throw;
      }
      try {
        auto out = f(conn_);
        healthy = true;
        return out;
      } catch (const Lost& e) {
        drop();
        if (attempt > 0 || e.committing) {
          healthy = false;
          throw StoreError(StoreError::Kind::unavailable, e.what());
        }
      }
    }
  }
  // A ping (SELECT 1, reconnecting when needed) unless a call holds the mutex; sets healthy.
  void ping();
  const std::string& where() const { return where_; }
  std::atomic<bool> healthy{false};

 private:
  void ensure();  // (re)connects when there is no good connection; throws unavailable
  void drop();
  const std::string uri_, where_;
  PGconn* conn_ = nullptr;
  std::mutex mu_;
};

}  // namespace server::storage::pg
