#include "tests/server/support/pg_cluster.hpp"

#include <fcntl.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <libpq-fe.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace test_server {

namespace fs = std::filesystem;

namespace {

std::string bin_dir() {
  const char* b = std::getenv("ARABESQUE_PG_BIN");
  return b && *b ? b : "/usr/lib/postgresql/15/bin";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `args` (as postgres when root), output appended to `log`; returns the exit status.
int run(std::vector<std::string> args, const std::string& log) {
  if (geteuid() == 0) args.insert(args.begin(), {"/usr/sbin/runuser", "-u", "postgres", "--"});
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0666);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    // the postgres user may not be allowed into the test's working folder
    if (chdir("/") != 0) _exit(126);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void give_to_postgres(const std::string& path) {
  if (geteuid() != 0) return;
  const passwd* pw = getpwnam("postgres");
  if (!pw) throw std::runtime_error("no postgres user to run PostgreSQL as (root is refused)");
  if (chown(path.c_str(), pw->pw_uid, pw->pw_gid) != 0)
    throw std::runtime_error("cannot give " + path + " to the postgres user");
}

}  // namespace

std::string PgCluster::missing() {
  for (const char* p : {"initdb", "pg_ctl", "postgres"})
    if (access((bin_dir() + "/" + p).c_str(), X_OK) != 0)
      return "PostgreSQL binaries missing (" + bin_dir() + "/" + p +
             "; Debian: apt-get install postgresql-15): the PostgreSQL tests are skipped";
  if (geteuid() == 0 && !getpwnam("postgres"))
    return "no postgres user to run PostgreSQL as: the PostgreSQL tests are skipped";
  return {};
}

PgCluster::PgCluster(std::string dir, bool attach) : dir_(std::move(dir)) {
  running_ = attach;
  stop_at_end_ = !attach;
}

PgCluster::PgCluster(std::string dir) : dir_(std::move(dir)) {
  if (const std::string m = missing(); !m.empty()) throw std::runtime_error(m);
  if (dir_.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/arabesque-pg-XXXXXX";
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
    owned_dir_ = true;
  }
  fs::create_directories(dir_);
  give_to_postgres(dir_);
  if (!fs::exists(dir_ + "/data/PG_VERSION")) {
    const std::string log = dir_ + "/initdb.log";
    if (run({bin_dir() + "/initdb", "-D", dir_ + "/data", "-A", "trust", "-U", "postgres", "-E",
             "UTF8", "--locale=C", "--no-sync"},
            log) != 0)
      throw std::runtime_error("initdb failed:\n" + slurp(log));
  }
  start();
}

PgCluster::~PgCluster() {
  if (stop_at_end_) {
    try {
      stop();
    } catch (...) {
    }
  }
  if (owned_dir_) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
}

void PgCluster::start() {
  if (running_) return;
  const std::string log = dir_ + "/server.log";
  const std::string opts = "-c listen_addresses='' -k " + dir_ +
                           " -c fsync=off -c full_page_writes=off -c max_connections=200";
  if (run({bin_dir() + "/pg_ctl", "-D", dir_ + "/data", "-l", log, "-w", "-t", "30", "-o", opts,
           "start"},
          dir_ + "/pg_ctl.log") != 0)
    throw std::runtime_error("pg_ctl start failed:\n" + slurp(dir_ + "/pg_ctl.log") + slurp(log));
  running_ = true;
}

void PgCluster::stop() {
  if (!running_) return;
  run({bin_dir() + "/pg_ctl", "-D", dir_ + "/data", "-m", "fast", "-w", "-t", "30", "stop"},
      dir_ + "/pg_ctl.log");
  running_ = false;
}

std::string PgCluster::uri(const std::string& db) const {
  return "postgresql://postgres@/" + db + "?host=" + dir_;
}

std::string PgCluster::create_database(const std::string& db) {
  std::unique_ptr<PGconn, decltype(&PQfinish)> c(PQconnectdb(uri("postgres").c_str()), &PQfinish);
  if (PQstatus(c.get()) != CONNECTION_OK)
    throw std::runtime_error("cannot connect to the test cluster: " +
                             std::string(PQerrorMessage(c.get())));
  const char* params[] = {db.c_str()};
  std::unique_ptr<PGresult, decltype(&PQclear)> q(
      PQexecParams(c.get(), "SELECT 1 FROM pg_database WHERE datname = $1", 1, nullptr, params,
                   nullptr, nullptr, 0),
      &PQclear);
  if (PQresultStatus(q.get()) != PGRES_TUPLES_OK)
    throw std::runtime_error(PQresultErrorMessage(q.get()));
  if (PQntuples(q.get()) == 0) {
    const std::string sql = "CREATE DATABASE \"" + db + "\"";
    std::unique_ptr<PGresult, decltype(&PQclear)> r(PQexec(c.get(), sql.c_str()), &PQclear);
    if (PQresultStatus(r.get()) != PGRES_COMMAND_OK)
      throw std::runtime_error(sql + ": " + PQresultErrorMessage(r.get()));
  }
  return uri(db);
}

std::unique_ptr<PgCluster> PgCluster::attach(const std::string& dir) {
  return std::unique_ptr<PgCluster>(new PgCluster(dir, true));
}

PgCluster& PgCluster::shared() {
  static std::unique_ptr<PgCluster> cluster = [] {
    const char* dir = std::getenv("ARABESQUE_TEST_PG");
    if (dir && *dir && fs::exists(std::string(dir) + "/data/postmaster.pid"))
      return std::unique_ptr<PgCluster>(new PgCluster(dir, true));
    return std::make_unique<PgCluster>();
  }();
  return *cluster;
}

}  // namespace test_server
