// BMN text v1 tokenizer: bytes to lines, lines to tokens.
//
// Contract:
// - Works on any byte sequence; never reads outside the given text.
// - Tokens are views into the text given to `tokenize` (no allocation per token): they are valid
//   only as long as that text is.
// - Positions are 1-based; columns count Unicode code points from the start of the line (a tab is
//   one column; a UTF-8 byte order mark at the start of the text is not part of line 1).
// - A line is checked (`check_line`) before it is tokenized; `tokenize` relies on the line being
//   valid UTF-8 without control characters.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/score/ast.hpp"

namespace engine::score {

enum class TokenKind : std::uint8_t {
  word,    // [A-Za-z][A-Za-z0-9_-]*: a keyword, a dancer id or a misspelling of either
  number,  // anything that starts like a number; checked by parse_decimal when used
  string,  // "..." including the quotes; see unescape()
  comma,
  slash,
  end,  // end of the line's content (before any comment); its column is just past the content
};

struct Token {
  TokenKind kind = TokenKind::end;
  std::string_view text;  // as written; empty for `end`
  SourcePos pos;
};

// A lexical problem: what the parser turns into a Diagnostic.
struct LexError {
  SourcePos pos;
  std::string token;  // as written; an invalid byte is written as 0xHH
  std::string message;
  std::string expected;
  std::string hint;
};

// One physical line, without its terminator (LF or CRLF).
struct Line {
  std::string_view text;
  std::uint32_t number = 0;  // 1-based
};

// Splits text into lines at LF; a CR right before the LF is dropped; a leading UTF-8 byte order
// mark is skipped. A text ending with LF has no empty last line after it.
class LineSplitter {
 public:
  explicit LineSplitter(std::string_view text);
  bool next(Line& out);
  std::uint32_t lines_read() const { return number_; }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
  std::uint32_t number_ = 0;
};

// Checks one line's bytes: valid UTF-8 (no overlong forms, surrogates or code points past
// U+10FFFF), no control characters other than tab (a CR is allowed only as part of CRLF, which the
// splitter already removed). Returns the first problem. `ascii` tells whether every byte is < 0x80.
std::optional<LexError> check_line(std::string_view text, std::uint32_t line, bool& ascii);

// Tokenizes a checked line into `out` (cleared first; the last token is always `end` unless an
// error is returned). Stops at the first lexical error and returns it.
std::optional<LexError> tokenize(std::string_view text, std::uint32_t line, bool ascii,
                                 std::vector<Token>& out);

// Number of leading spaces and tabs.
std::size_t indentation(std::string_view text);

enum class NumberError : std::uint8_t {
  none,
  malformed,     // not of the form [+-]digits[.digits] or [+-].digits
  exponent,      // 1e309
  hexadecimal,   // 0x1F
  trailing_dot,  // 5.
  too_long,      // more than kMaxNumberLength characters
};
inline constexpr std::size_t kMaxNumberLength = 32;

// Parses a decimal number as written in a score: optional sign, digits, optional fraction
// (`154`, `-0.25`, `.5`, `+1`). No exponent, no hex, no inf/nan. The result is always finite.
NumberError parse_decimal(std::string_view text, double& out);
// A sentence fragment for an error message ("exponents are not allowed", ...).
std::string_view describe(NumberError e);
// `nan`, `inf`, `infinity` in any case: words some programs write for non-finite numbers.
bool is_non_finite_word(std::string_view word);

// The value of a string token (with its quotes): `\"` and `\\` unescaped.
std::string unescape(std::string_view quoted);

// "0x3F" for a byte.
std::string hex_byte(unsigned char b);

}  // namespace engine::score
