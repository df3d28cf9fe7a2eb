// libFuzzer target: parse() on arbitrary bytes must never crash, and its result must keep the
// contract: a score XOR errors, at most kMaxErrors errors, every error tied to a line.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "engine/score/parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace engine::score;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const ParseResult r = parse(text, "fuzz.bmn");
  if (r.score.has_value() == !r.errors.empty()) std::abort();  // exactly one of the two
  if (r.errors.size() > kMaxErrors) std::abort();
  for (const Diagnostic& d : r.errors) {
    if (d.pos.line < 1 || d.pos.column < 1 || d.message.empty()) std::abort();
    if (d.format().empty()) std::abort();
  }
  if (r.score) {
    if (r.score->frames.size() > kMaxFrames || r.score->header.dancers.empty()) std::abort();
    for (const Frame& f : r.score->frames) {
      if (f.dancer.empty() || f.count < 1.0 || f.count >= r.score->header.meter.counts + 1.0) {
        std::abort();
      }
    }
  }
  return 0;
}
