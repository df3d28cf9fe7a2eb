// Command-line parsing for `arabesque`: `--flag value`, `--flag=value` and positionals.
//
// Contract: parse() never throws; unknown flags, missing values and bad numbers come back as a
// message for stderr (exit code 2, usage).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/motion/motion.hpp"

namespace server::cli {

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;  // "--fps" -> "30"; flags without value -> ""
  bool help = false;
  std::string error;  // non-empty: a usage error
};

// `with_value` lists the flags that take a value; `bare` those that don't.
Args parse(int argc, char** argv, int first, const std::vector<std::string>& with_value,
           const std::vector<std::string>& bare = {});

// A finite number in [lo, hi], or a message.
std::optional<double> number(const std::string& text, double lo, double hi, std::string& error,
                             const std::string& what);

// `weight=W,time=T,space=S` (any non-empty subset, each -1..1) into an override; false with
// `error` set on bad input.
bool parse_effort(const std::string& text, engine::motion::EffortOverride& out, std::string& error);

}  // namespace server::cli
