#include "server/storage/pg_common.hpp"

#include <vector>

namespace server::storage::pg {

namespace {
void no_notices(void*, const char*) {}
}  // namespace

std::string trimmed(const char* s) {
  std::string out = s ? s : "";
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

void fail(PGconn* c, PGresult* res, const std::string& what, bool committing) {
  const std::string msg =
      "PostgreSQL: " + what + ": " + trimmed(res ? PQresultErrorMessage(res) : PQerrorMessage(c));
  if (PQstatus(c) != CONNECTION_OK) throw Lost(msg, committing);
  const char* state = res ? PQresultErrorField(res, PG_DIAG_SQLSTATE) : nullptr;
  const std::string code = state ? state : "";
  // 57P01-57P03: the server is shutting down or not yet accepting (the connection goes next)
  if (code.rfind("57P", 0) == 0) throw Lost(msg, committing);
  if (code == "53100") throw StoreError(StoreError::Kind::full, msg);
  if (code == "XX001" || code == "XX002") throw StoreError(StoreError::Kind::corrupt, msg);
  throw StoreError(StoreError::Kind::unavailable, msg);
}

Result run(PGconn* c, const char* sql, std::initializer_list<const std::string*> params,
           bool committing) {
  std::vector<const char*> values;
  for (const auto* p : params) values.push_back(p ? p->c_str() : nullptr);
  Result r(PQexecParams(c, sql, static_cast<int>(values.size()), nullptr, values.data(), nullptr,
                        nullptr, 0),
           &PQclear);
  const auto st = r ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) fail(c, r.get(), sql, committing);
  return r;
}

std::string text(const Result& r, int row, int col) {
  return std::string(PQgetvalue(r.get(), row, col),
                     static_cast<std::size_t>(PQgetlength(r.get(), row, col)));
}

std::int64_t integer(const Result& r, int row, int col) {
  return std::stoll(PQgetvalue(r.get(), row, col));
}

PGconn* connect(const std::string& uri, const std::string& where) {
  // keywords before "dbname" are defaults; the URI (expanded from dbname) overrides them
  const char* keys[] = {"connect_timeout", "application_name", "dbname", nullptr};
  const char* values[] = {"2", "arabesque", uri.c_str(), nullptr};
  PGconn* c = PQconnectdbParams(keys, values, 1);
  if (!c || PQstatus(c) != CONNECTION_OK) {
    const std::string msg =
        "cannot connect to " + where + ": " + trimmed(c ? PQerrorMessage(c) : "out of memory");
    if (c) PQfinish(c);
    throw StoreError(StoreError::Kind::unavailable, msg);
  }
  PQsetNoticeProcessor(c, no_notices, nullptr);
  return c;
}

void Connection::drop() {
  if (conn_) PQfinish(conn_);
  conn_ = nullptr;
}

void Connection::ensure() {
  if (conn_ && PQstatus(conn_) == CONNECTION_OK) {
    // a connection the server closed meanwhile (restart, shutdown) shows up here, before the
    // call's first statement: read what is pending without blocking
    if (PQconsumeInput(conn_) && PQstatus(conn_) == CONNECTION_OK) return;
  }
  drop();
  conn_ = connect(uri_, where_);
}

void Connection::ping() {
  std::unique_lock lock(mu_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // a call is in progress: it sets healthy
  try {
    ensure();
    run(conn_, "SELECT 1");
    healthy = true;
  } catch (const StoreError&) {
    drop();
    healthy = false;
  }
}

}  // namespace server::storage::pg
