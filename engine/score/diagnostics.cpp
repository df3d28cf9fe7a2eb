#include "engine/score/diagnostics.hpp"

#include <algorithm>
#include <array>

namespace engine::score {

namespace {

constexpr char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

// Words longer than this are never close to a keyword (and would make the table large).
constexpr std::size_t kMaxCompared = 64;

// Edit distance (Levenshtein, with a swap of two neighbouring letters counting as one edit),
// ASCII case-insensitive; both strings at most kMaxCompared bytes.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::array<std::size_t, kMaxCompared + 1> before{}, prev{}, row{};
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = lower(a[i - 1]) == lower(b[j - 1]);
      std::size_t d = std::min({prev[j] + 1, row[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1])) {
        d = std::min(d, before[j - 2] + 1);
      }
      row[j] = d;
    }
    before = prev;
    prev = row;
  }
  return prev[b.size()];
}

}  // namespace

std::string Diagnostic::format() const {
  std::string out = file;
  out += ':';
  out += std::to_string(pos.line);
  out += ':';
  out += std::to_string(pos.column);
  out += severity == Severity::error ? ": error: " : ": warning: ";
  out += message;
  return out;
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  if (word.empty() || word.size() > kMaxCompared) return {};
  // Close means: at most a third of the word's letters changed, and at least one kept.
  const std::size_t limit = std::max<std::size_t>(1, word.size() / 3);
  std::size_t best = limit + 1;
  const std::string* found = nullptr;
  for (const auto& c : candidates) {
    if (c.size() > kMaxCompared) continue;
    const std::size_t longer = std::max(c.size(), word.size());
    const std::size_t shorter = std::min(c.size(), word.size());
    if (longer - shorter > limit) continue;  // the distance is at least the length difference
    const std::size_t d = edit_distance(word, c);
    if (d < best && d < c.size()) {
      best = d;
      found = &c;
    }
  }
  return found ? *found : std::string{};
}

}  // namespace engine::score
