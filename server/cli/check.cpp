#include <iostream>

#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/load.hpp"

namespace server::cli {

namespace {
constexpr const char* kCheckUsage =
    "usage: arabesque check FILE...\n"
    "\n"
    "Validates BMN text scores. Every error is printed on stderr as\n"
    "file:line:col: error: message; the rules' corrections as warnings.\n"
    "Exit status: 0 all valid, 1 errors, 2 usage.\n";
}

int check(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {}, {"--quiet"});
  if (a.help) {
    std::cout << kCheckUsage;
    return 0;
  }
  if (!a.error.empty() || a.positional.empty()) {
    std::cerr << "arabesque check: " << (a.error.empty() ? "no score given" : a.error) << "\n"
              << kCheckUsage;
    return 2;
  }
  const bool quiet = a.options.count("--quiet") > 0;
  bool any_error = false;
  engine::pipeline::Options keys_only;  // the key poses are what check judges
  keys_only.motion = false;
  for (const std::string& path : a.positional) any_error |= report(load(path, keys_only), quiet);
  return any_error ? 1 : 0;
}

}  // namespace server::cli
