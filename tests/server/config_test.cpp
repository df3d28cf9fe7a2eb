#include "server/config.hpp"

#include <gtest/gtest.h>

#include <map>

namespace server {
namespace {

Config parse(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
  std::vector<char*> argv;
  static std::string prog = "arabesque", cmd = "serve";
  argv.push_back(prog.data());
  argv.push_back(cmd.data());
  for (auto& a : args) argv.push_back(a.data());
  return parse_config(static_cast<int>(argv.size()), argv.data(), 2, [&](const char* n) {
    auto it = env.find(n);
    return it == env.end() ? static_cast<const char*>(nullptr) : it->second.c_str();
  });
}

TEST(Config, Defaults) {
  const Config c = parse({}, {{"HOME", "/home/x"}});
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.host, "127.0.0.1");
  EXPECT_EQ(c.port, 8080);
  EXPECT_EQ(c.tick_hz, 60.0);
  EXPECT_EQ(c.data_dir, "/home/x/.local/share/arabesque");
  EXPECT_TRUE(c.token.empty());
  EXPECT_TRUE(c.origins.empty());
  EXPECT_EQ(parse({}, {{"XDG_DATA_HOME", "/xdg"}}).data_dir, "/xdg/arabesque");
  EXPECT_EQ(parse({}).data_dir, "data");
}

TEST(Config, FlagsWinOverEnvironment) {
  const Config c = parse({"--port", "9000", "--tick-hz=30", "--origin", "http://a", "--origin",
                          "http://b", "--token", "t0123456789abcdef"},
                         {{"ARABESQUE_PORT", "7000"},
                          {"ARABESQUE_HOST", "127.0.0.2"},
                          {"ARABESQUE_ORIGIN", "http://c,http://d"}});
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.port, 9000);
  EXPECT_EQ(c.host, "127.0.0.2");
  EXPECT_EQ(c.tick_hz, 30.0);
  EXPECT_EQ(c.origins, (std::vector<std::string>{"http://a", "http://b"}));
  EXPECT_EQ(c.token, "t0123456789abcdef");
  EXPECT_EQ(parse({}, {{"ARABESQUE_ORIGIN", "http://c,http://d"}}).origins.size(), 2u);
}

TEST(Config, BadValuesAreUsageErrors) {
  EXPECT_NE(parse({"--tick-hz", "5"}).error, "");
  EXPECT_NE(parse({"--tick-hz", "121"}).error, "");
  EXPECT_NE(parse({"--tick-hz", "nan"}).error, "");
  EXPECT_NE(parse({"--port", "70000"}).error, "");
  EXPECT_NE(parse({"--port", "1.5"}).error, "");
  EXPECT_NE(parse({"--port"}).error, "");
  EXPECT_NE(parse({"--bogus"}).error, "");
  EXPECT_NE(parse({}, {{"ARABESQUE_TICK_HZ", "1000"}}).error, "");
  EXPECT_NE(parse({"--room-capacity", "0"}).error, "");
  EXPECT_NE(parse({"--room-capacity", "4097"}).error, "");
  EXPECT_NE(parse({"--room-capacity", "2.5"}).error, "");
  EXPECT_TRUE(parse({"--help"}).help);
}

TEST(Config, RoomCapacityFromFlagOrEnvironment) {
  EXPECT_EQ(parse({}).room_capacity, 64u);
  EXPECT_EQ(parse({"--room-capacity", "600"}).room_capacity, 600u);
  EXPECT_EQ(parse({}, {{"ARABESQUE_ROOM_CAPACITY", "200"}}).room_capacity, 200u);
  EXPECT_EQ(parse({"--room-capacity=10"}, {{"ARABESQUE_ROOM_CAPACITY", "200"}}).room_capacity, 10u);
}

TEST(Config, TheStoreIsTheDataFolderUnlessAPostgresqlUri) {
  EXPECT_EQ(parse({}).store, "");
  EXPECT_EQ(parse({"--store", "postgresql://db/arabesque"}).store, "postgresql://db/arabesque");
  EXPECT_EQ(parse({}, {{"ARABESQUE_STORE", "postgres://db/a"}}).store, "postgres://db/a");
  EXPECT_NE(parse({"--store", "/var/lib/arabesque"}).error.find("PostgreSQL URI"),
            std::string::npos);
  EXPECT_NE(parse({"--store", "mysql://db/a"}).error, "");
  EXPECT_NE(parse({"--store", "postgresql://db/a", "--max-db-mib", "5"}).error.find("SQLite"),
            std::string::npos);
}

TEST(Config, NonLoopbackNeedsATokenUnlessDisabled) {
  EXPECT_NE(parse({"--host", "0.0.0.0"}).error, "");
  EXPECT_EQ(parse({"--host", "0.0.0.0", "--token", "x123456789abcdef"}).error, "");
  EXPECT_EQ(parse({"--host", "0.0.0.0", "--no-token"}).error, "");
  EXPECT_EQ(parse({"--host", "0.0.0.0"}, {{"ARABESQUE_NO_TOKEN", "1"}}).error, "");
  EXPECT_EQ(parse({"--host", "localhost"}).error, "");
  EXPECT_EQ(parse({"--host", "::1"}).error, "");
  EXPECT_EQ(parse({"--host", "127.0.0.9"}).error, "");
  EXPECT_EQ(parse({"--host", "[::1]"}).error, "");
}

// Loopback is decided by address: a DNS name that only starts with "127." is not one.
TEST(Config, LoopbackIsAnAddressNotAPrefix) {
  EXPECT_NE(parse({"--host", "127.evil.example"}).error, "");
  EXPECT_NE(parse({"--host", "127.0.0.1.nip.io"}).error, "");
  EXPECT_TRUE(is_loopback_host("127.1.2.3"));
  EXPECT_TRUE(is_loopback_host("::ffff:127.0.0.1"));
  EXPECT_FALSE(is_loopback_host("127.example"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
}

// A token that guesses in a moment, and flags that contradict, are refused at start.
TEST(Config, WeakTokensAndContradictoryFlagsAreRefused) {
  EXPECT_NE(parse({"--token", " "}).error, "");
  EXPECT_NE(parse({"--token", "a"}).error, "");
  EXPECT_NE(parse({"--token", "0123456789abcde"}).error, "") << "15 bytes";
  EXPECT_EQ(parse({"--token", "0123456789abcdef"}).error, "") << "16 bytes";
  EXPECT_NE(parse({"--token", "                "}).error, "") << "blank";
  EXPECT_NE(parse({"--token", "0123456789abcdef", "--no-token"}).error, "");
  EXPECT_NE(parse({"--host", "0.0.0.0", "--no-token"}, {{"ARABESQUE_TOKEN", "0123456789abcdef"}})
                .error,
            "");
}

TEST(Config, AllowedHostsFromFlagsAndEnvironment) {
  EXPECT_EQ(parse({"--allowed-host", "studio.example", "--allowed-host", "b.example"}).allowed_hosts,
            (std::vector<std::string>{"studio.example", "b.example"}));
  EXPECT_EQ(parse({}, {{"ARABESQUE_ALLOWED_HOSTS", "a.example,b.example"}}).allowed_hosts.size(), 2u);
}

}  // namespace
}  // namespace server
