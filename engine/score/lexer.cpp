#include "engine/score/lexer.hpp"

#include <charconv>
#include <cmath>

#include "engine/score/vocabulary.hpp"

namespace engine::score {

namespace {

constexpr bool is_letter(unsigned char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}
constexpr bool is_digit(unsigned char c) { return c >= '0' && c <= '9'; }
constexpr bool is_word_char(unsigned char c) {
  return is_letter(c) || is_digit(c) || c == '_' || c == '-';
}
constexpr bool is_number_char(unsigned char c) { return is_word_char(c) || c == '.' || c == '+'; }
constexpr bool is_continuation(unsigned char c) { return (c & 0xC0) == 0x80; }

// Length of the UTF-8 sequence that starts with `lead` in a checked line.
std::size_t sequence_length(unsigned char lead) {
  if (lead < 0x80) return 1;
  if (lead < 0xE0) return 2;
  if (lead < 0xF0) return 3;
  return 4;
}

const char* control_name(unsigned char b) {
  switch (b) {
    case 0x00:
      return "NUL";
    case 0x0D:
      return "carriage return";
    case 0x1B:
      return "escape";
    case 0x7F:
      return "DEL";
    default:
      return nullptr;
  }
}

// Columns of byte offsets in one line, for offsets asked in increasing order.
class ColumnCounter {
 public:
  ColumnCounter(std::string_view text, bool ascii) : text_(text), ascii_(ascii) {}
  std::uint32_t at(std::size_t offset) {
    if (ascii_) return static_cast<std::uint32_t>(offset + 1);
    if (offset < offset_) {  // not expected; recount from the start
      offset_ = 0;
      column_ = 1;
    }
    for (; offset_ < offset && offset_ < text_.size(); ++offset_) {
      if (!is_continuation(static_cast<unsigned char>(text_[offset_]))) ++column_;
    }
    // column_ counted the characters that start before `offset`, plus one.
    return column_;
  }

 private:
  std::string_view text_;
  bool ascii_;
  std::size_t offset_ = 0;
  std::uint32_t column_ = 1;
};

}  // namespace

std::string hex_byte(unsigned char b) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  std::string out = "0x";
  out += kDigits[b >> 4];
  out += kDigits[b & 0xF];
  return out;
}

LineSplitter::LineSplitter(std::string_view text) : text_(text) {
  if (text_.size() >= 3 && static_cast<unsigned char>(text_[0]) == 0xEF &&
      static_cast<unsigned char>(text_[1]) == 0xBB &&
      static_cast<unsigned char>(text_[2]) == 0xBF) {
    at_ = 3;
  }
}

bool LineSplitter::next(Line& out) {
  if (at_ >= text_.size()) return false;
  const std::size_t nl = text_.find('\n', at_);
  std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
  std::string_view line = text_.substr(at_, end - at_);
  if (nl != std::string_view::npos && !line.empty() && line.back() == '\r') line.remove_suffix(1);
  at_ = nl == std::string_view::npos ? text_.size() : nl + 1;
  out.text = line;
  out.number = ++number_;
  return true;
}

std::optional<LexError> check_line(std::string_view text, std::uint32_t line, bool& ascii) {
  ascii = true;
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::uint32_t column = 1;
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = p[i];
    if (c >= 0x20 && c < 0x7F) {
      ++i;
      ++column;
      continue;
    }
    if (c < 0x80) {
      if (c == '\t') {
        ++i;
        ++column;
        continue;
      }
      LexError e;
      e.pos = {line, column};
      e.token = hex_byte(c);
      const char* name = control_name(c);
      e.message = std::string("control character ") + e.token;
      if (name) e.message += std::string(" (") + name + ")";
      e.message += " in the text";
      if (c == 0x0D) {
        e.hint = "lines end with LF or CRLF; a carriage return alone is not a line end";
      } else if (c == 0x00) {
        e.hint = "a score is UTF-8 text; is this a binary file?";
      } else {
        e.hint = "only tab is allowed among the control characters; remove it";
      }
      return e;
    }
    ascii = false;
    // Multi-byte sequence: find its length and the valid range of its second byte.
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;  // nothing past U+10FFFF
    }
    bool ok = len != 0 && i + len <= n;
    if (ok) {
      ok = p[i + 1] >= lo && p[i + 1] <= hi;
      for (std::size_t k = 2; ok && k < len; ++k) ok = is_continuation(p[i + k]);
    }
    if (!ok) {
      LexError e;
      e.pos = {line, column};
      e.token = hex_byte(c);
      e.message = "invalid UTF-8 byte " + e.token;
      e.hint = "a score is UTF-8 text; save it as UTF-8";
      return e;
    }
    i += len;
    ++column;
  }
  return std::nullopt;
}

std::size_t indentation(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
  return i;
}

std::optional<LexError> tokenize(std::string_view text, std::uint32_t line, bool ascii,
                                 std::vector<Token>& out) {
  out.clear();
  ColumnCounter columns(text, ascii);
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  std::size_t content_end = indentation(text);
  auto error = [&](std::size_t at, std::size_t len, std::string message, std::string expected,
                   std::string hint) {
    LexError e;
    e.pos = {line, columns.at(at)};
    e.token = std::string(text.substr(at, len));
    e.message = std::move(message);
    e.expected = std::move(expected);
    e.hint = std::move(hint);
    return e;
  };
  while (i < n) {
    const unsigned char c = p[i];
    if (c == ' ' || c == '\t') {
      ++i;
      continue;
    }
    if (c == '#') break;
    const std::size_t start = i;
    TokenKind kind;
    if (is_letter(c)) {
      kind = TokenKind::word;
      while (i < n && is_word_char(p[i])) ++i;
    } else if (is_digit(c) || (c == '.' && i + 1 < n && is_digit(p[i + 1])) ||
               ((c == '-' || c == '+') && i + 1 < n && (is_digit(p[i + 1]) || p[i + 1] == '.'))) {
      kind = TokenKind::number;
      ++i;
      while (i < n && is_number_char(p[i])) ++i;
    } else if (c == '"') {
      kind = TokenKind::string;
      ++i;
      bool closed = false;
      while (i < n) {
        if (p[i] == '\\') {
          if (i + 1 < n && (p[i + 1] == '"' || p[i + 1] == '\\')) {
            i += 2;
            continue;
          }
          const std::size_t len = i + 1 < n ? 1 + sequence_length(p[i + 1]) : 1;
          return error(i, len,
                       "unknown escape \"" + std::string(text.substr(i, len)) + "\" in a string",
                       "\\\" or \\\\", "a string holds any other character as it is");
        }
        if (p[i] == '"') {
          ++i;
          closed = true;
          break;
        }
        ++i;
      }
      if (!closed) {
        return error(start, 1, "unterminated string", "a closing \" on the same line",
                     "strings end on the line they start");
      }
    } else if (c == ',') {
      kind = TokenKind::comma;
      ++i;
    } else if (c == '/') {
      kind = TokenKind::slash;
      ++i;
    } else {
      const std::size_t len = std::min(sequence_length(c), n - i);
      const std::string_view ch = text.substr(i, len);
      std::string hint;
      if (ch == "\xE2\x80\x9C" || ch == "\xE2\x80\x9D") {
        hint = "strings use straight double quotes \"...\"";
      } else if (c == '-' || c == '+' || c == '.') {
        hint = "a number has its digits right after the sign or point, as in -0.5";
      } else if (c == ';') {
        hint = "one statement per line; a comment starts with #";
      }
      return error(i, len, "unexpected character \"" + std::string(ch) + "\"",
                   "a keyword, a number or a string", std::move(hint));
    }
    out.push_back(Token{kind, text.substr(start, i - start), SourcePos{line, columns.at(start)}});
    content_end = i;
  }
  out.push_back(Token{TokenKind::end, {}, SourcePos{line, columns.at(content_end)}});
  return std::nullopt;
}

NumberError parse_decimal(std::string_view text, double& out) {
  if (text.size() > kMaxNumberLength) return NumberError::too_long;
  std::size_t i = 0;
  const std::size_t n = text.size();
  if (i < n && (text[i] == '-' || text[i] == '+')) ++i;
  const std::size_t body = i;
  std::size_t int_digits = 0, frac_digits = 0;
  while (i < n && is_digit(static_cast<unsigned char>(text[i]))) ++i, ++int_digits;
  bool dot = false;
  if (i < n && text[i] == '.') {
    dot = true;
    ++i;
    while (i < n && is_digit(static_cast<unsigned char>(text[i]))) ++i, ++frac_digits;
  }
  if (i != n || (int_digits == 0 && frac_digits == 0)) {
    if (n - body >= 2 && text[body] == '0' && (text[body + 1] == 'x' || text[body + 1] == 'X')) {
      return NumberError::hexadecimal;
    }
    if (i < n && (text[i] == 'e' || text[i] == 'E') && int_digits + frac_digits > 0) {
      return NumberError::exponent;
    }
    return NumberError::malformed;
  }
  if (dot && frac_digits == 0) return NumberError::trailing_dot;
  if (int_digits + frac_digits <= 15) {
    // Exact: the digits form an integer below 2^53 and 10^frac_digits is exact, so the one
    // division is correctly rounded, as from_chars would be.
    static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
    std::uint64_t digits = 0;
    for (std::size_t k = body; k < n; ++k) {
      if (text[k] != '.') digits = digits * 10 + static_cast<std::uint64_t>(text[k] - '0');
    }
    double v = static_cast<double>(digits) / kPow10[frac_digits];
    if (text[0] == '-') v = -v;
    out = v + 0.0;
    return NumberError::none;
  }
  const char* first = text.data() + body;
  const char* last = text.data() + n;
  double v = 0.0;
  const auto r = std::from_chars(first, last, v, std::chars_format::fixed);
  if (r.ec != std::errc{} || r.ptr != last || !std::isfinite(v)) return NumberError::malformed;
  if (text[0] == '-') v = -v;
  out = v + 0.0;  // no negative zero
  return NumberError::none;
}

std::string_view describe(NumberError e) {
  switch (e) {
    case NumberError::none:
      return "";
    case NumberError::malformed:
      return "numbers are decimal, such as 154, -0.25 or .5";
    case NumberError::exponent:
      return "exponents are not allowed; write the decimal value";
    case NumberError::hexadecimal:
      return "hexadecimal numbers are not allowed; write it in decimal";
    case NumberError::trailing_dot:
      return "a decimal point needs a digit after it, as in 5.0";
    case NumberError::too_long:
      return "the number is too long (at most 32 characters)";
  }
  return "";
}

bool is_non_finite_word(std::string_view word) {
  return iequals(word, "nan") || iequals(word, "inf") || iequals(word, "infinity");
}

std::string unescape(std::string_view quoted) {
  if (quoted.size() >= 2 && quoted.front() == '"' && quoted.back() == '"') {
    quoted = quoted.substr(1, quoted.size() - 2);
  }
  std::string out;
  out.reserve(quoted.size());
  for (std::size_t i = 0; i < quoted.size(); ++i) {
    if (quoted[i] == '\\' && i + 1 < quoted.size()) ++i;
    out += quoted[i];
  }
  return out;
}

}  // namespace engine::score
