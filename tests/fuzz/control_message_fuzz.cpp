// Fuzzes the control-message path of a room: proto::parse_control, proto::check_control against
// a fixed score timeline, then server::rooms::Clock::apply (server/rooms/clock.hpp).
// Invariants: never crashes; an accepted message keeps the clock's time finite and within the
// score (or the loop), the tempo in range and seq increasing by one.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "proto/messages.hpp"
#include "server/rooms/clock.hpp"

namespace {
server::rooms::Timeline timeline() {
  server::rooms::Timeline t;
  t.duration = 5.5;
  for (int b = 1; b <= 4; ++b) t.bars.push_back(proto::Bar{b, (b - 1) * 1.5, 1.5, 3});
  t.dancers = {proto::Dancer{"A", "Odette", {0.0}}, proto::Dancer{"B", "Siegfried", {0.0}}};
  return t;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const server::rooms::Timeline tl = timeline();
  static server::rooms::Clock clock(tl, 1'000'000);
  static std::uint64_t now = 1'000'000;
  now += 16'667;
  const auto parsed =
      proto::parse_control(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!parsed) return 0;
  if (proto::check_control(*parsed.control, tl.bars, tl.duration, tl.dancers)) return 0;
  const auto seq = clock.state().seq;
  clock.apply(parsed.control->body, now);
  const auto& s = clock.state();
  if (s.seq != seq + 1) std::abort();
  if (!std::isfinite(s.time) || s.time < 0 || s.tempo < proto::kMinTempo ||
      s.tempo > proto::kMaxTempo)
    std::abort();
  const double t = clock.time_at(now + 10'000'000);
  if (!std::isfinite(t) || t < 0) std::abort();
  if (!s.loop && t > tl.duration) std::abort();
  if (s.loop && (t < tl.bar_start(s.loop->from_bar) || t >= tl.bar_end(s.loop->to_bar)))
    std::abort();
  return 0;
}
