// arabesque: one program for the command line and the rehearsal service (server/README.md).
#include <cstring>
#include <iostream>

#include "server/cli/commands.hpp"
#include "server/server.hpp"

namespace {
constexpr const char* kUsage =
    "usage: arabesque COMMAND [ARGS]\n"
    "\n"
    "  check FILE...        validate BMN text scores\n"
    "  pose FILE [...]      print the dancers' poses as JSON\n"
    "  export FILE ...      write the animated dancers as glTF binary or BVH\n"
    "  avatar -o OUT        write the default avatar as glTF binary\n"
    "  serve [...]          run the rehearsal service\n"
    "  migrate --data DIR --store URI  copy a SQLite store's scores into PostgreSQL\n"
    "\n"
    "`arabesque COMMAND --help` describes each command.\n";
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const char* cmd = argv[1];
  if (!std::strcmp(cmd, "--help") || !std::strcmp(cmd, "-h") || !std::strcmp(cmd, "help")) {
    std::cout << kUsage;
    return 0;
  }
  if (!std::strcmp(cmd, "check")) return server::cli::check(argc, argv);
  if (!std::strcmp(cmd, "pose")) return server::cli::pose(argc, argv);
  // export and avatar (server/cli/export.cpp)
  if (!std::strcmp(cmd, "export")) return server::cli::export_motion(argc, argv);
  if (!std::strcmp(cmd, "avatar")) return server::cli::avatar(argc, argv);
  if (!std::strcmp(cmd, "serve")) return server::serve(argc, argv, 2);
  if (!std::strcmp(cmd, "migrate")) return server::migrate(argc, argv, 2);
  std::cerr << "arabesque: unknown command \"" << cmd << "\"\n" << kUsage;
  return 2;
}
