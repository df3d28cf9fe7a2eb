#include "server/scores/alignment.hpp"

#include <algorithm>
#include <charconv>
#include <set>

namespace server::scores {

namespace {

// The shortest text the parser reads back as `v`: plain digits when they fit the format's
// 32-character numbers, else the exponent form (which the parser refuses with its own message).
std::string number(double v) {
  char buf[400];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  if (r.ec != std::errc() || r.ptr - buf > 32) r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

Alignment alignment_of(const engine::score::Score& s) {
  Alignment a;
  a.offset = s.header.music.offset;
  for (const auto& m : s.header.music.markers) a.markers.push_back({m.bar, m.count, m.time});
  return a;
}

std::optional<std::string> Rewritten::field_of_line(std::uint32_t line) const {
  if (line < first_line || line >= first_line + statements) return std::nullopt;
  const std::size_t i = line - first_line;
  if (has_offset && i == 0) return std::string("/offset");
  return "/markers/" + std::to_string(has_offset ? i - 1 : i);
}

Rewritten with_alignment(std::string_view text, const engine::score::Score& parsed,
                         const Alignment& a) {
  std::set<std::uint32_t> drop;  // 1-based lines of the score's music statements
  if (parsed.header.music.offset_pos.line > 0) drop.insert(parsed.header.music.offset_pos.line);
  for (const auto& m : parsed.header.music.markers) drop.insert(m.pos.line);

  std::vector<std::string_view> lines;  // each with its line ending
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t nl = text.find('\n', at);
    const std::size_t end = nl == std::string_view::npos ? text.size() : nl + 1;
    lines.push_back(text.substr(at, end - at));
    at = end;
  }
  std::uint32_t insert_at = static_cast<std::uint32_t>(lines.size()) + 1;  // before this line
  if (!drop.empty()) {
    insert_at = *drop.begin();
  } else {
    if (!parsed.bars.empty()) insert_at = std::min(insert_at, parsed.bars.front().pos.line);
    if (!parsed.frames.empty()) insert_at = std::min(insert_at, parsed.frames.front().pos.line);
  }
  const std::string_view eol =
      !lines.empty() && lines.front().ends_with("\r\n") ? std::string_view("\r\n") : "\n";

  std::vector<std::string> statements;
  if (a.offset != 0.0 || !a.markers.empty()) statements.push_back("music at " + number(a.offset));
  for (const auto& m : a.markers) {
    std::string s = "music bar " + std::to_string(m.bar);
    if (m.count != 1.0) s += " count " + number(m.count);
    statements.push_back(s + " at " + number(m.time));
  }

  Rewritten out;
  out.has_offset = !statements.empty();
  out.statements = statements.size();
  std::uint32_t written = 0;  // lines written so far
  auto put_statements = [&] {
    out.first_line = written + 1;
    for (const auto& s : statements) {
      out.text += s;
      out.text += eol;
      ++written;
    }
  };
  bool put = false;
  for (std::uint32_t n = 1; n <= lines.size(); ++n) {
    if (n == insert_at) {
      // a last line without an ending gets one before the statements that follow it
      put_statements();
      put = true;
    }
    if (drop.contains(n)) continue;
    out.text += lines[n - 1];
    ++written;
  }
  if (!put) {
    if (!out.text.empty() && out.text.back() != '\n') out.text += eol;
    put_statements();
  }
  return out;
}

}  // namespace server::scores
