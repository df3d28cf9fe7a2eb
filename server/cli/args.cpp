#include "server/cli/args.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace server::cli {

Args parse(int argc, char** argv, int first, const std::vector<std::string>& with_value,
           const std::vector<std::string>& bare) {
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      a.help = true;
      continue;
    }
    if (s.size() > 2 && s.starts_with("--")) {
      std::string name = s, value;
      bool has_inline = false;
      if (const auto eq = s.find('='); eq != std::string::npos) {
        name = s.substr(0, eq);
        value = s.substr(eq + 1);
        has_inline = true;
      }
      const bool takes = std::find(with_value.begin(), with_value.end(), name) != with_value.end();
      const bool is_bare = std::find(bare.begin(), bare.end(), name) != bare.end();
      if (!takes && !is_bare) {
        a.error = "unknown option " + name;
        return a;
      }
      if (takes && !has_inline) {
        if (i + 1 >= argc) {
          a.error = name + " needs a value";
          return a;
        }
        value = argv[++i];
      }
      if (is_bare && has_inline) {
        a.error = name + " takes no value";
        return a;
      }
      a.options[name] = value;
      continue;
    }
    if (s == "-o") {
      if (i + 1 >= argc) {
        a.error = "-o needs a file name";
        return a;
      }
      a.options["-o"] = argv[++i];
      continue;
    }
    a.positional.push_back(s);
  }
  return a;
}

std::optional<double> number(const std::string& text, double lo, double hi, std::string& error,
                             const std::string& what) {
  double v = 0;
  const char* b = text.data();
  const char* e = text.data() + text.size();
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e || !std::isfinite(v)) {
    error = what + " must be a number, not \"" + text + "\"";
    return std::nullopt;
  }
  if (v < lo || v > hi) {
    error = what + " must lie in " + std::to_string(lo) + "…" + std::to_string(hi) + ", not " + text;
    return std::nullopt;
  }
  return v;
}

bool parse_effort(const std::string& text, engine::motion::EffortOverride& out,
                  std::string& error) {
  std::stringstream ss(text);
  std::string item;
  bool any = false;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    if (eq == std::string::npos || (key != "weight" && key != "time" && key != "space")) {
      error = "--effort takes weight=W,time=T,space=S, not \"" + item + "\"";
      return false;
    }
    const auto v = number(item.substr(eq + 1), -1, 1, error, "--effort " + key);
    if (!v) return false;
    const auto f = static_cast<float>(*v);
    (key == "weight" ? out.weight : key == "time" ? out.time : out.space) = f;
    any = true;
  }
  if (!any) error = "--effort takes weight=W,time=T,space=S";
  return any;
}

}  // namespace server::cli
