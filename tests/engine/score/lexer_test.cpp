#include "engine/score/lexer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace engine::score {
namespace {

std::vector<Line> split(std::string_view text) {
  std::vector<Line> out;
  LineSplitter s(text);
  Line l;
  while (s.next(l)) out.push_back(l);
  return out;
}

std::vector<Token> tokens(std::string_view line) {
  std::vector<Token> out;
  bool ascii = true;
  EXPECT_FALSE(check_line(line, 1, ascii));
  const auto e = tokenize(line, 1, ascii, out);
  EXPECT_FALSE(e) << (e ? e->message : "");
  return out;
}

std::optional<LexError> check(std::string_view line) {
  bool ascii = true;
  return check_line(line, 3, ascii);
}

std::optional<LexError> lex_error(std::string_view line) {
  std::vector<Token> out;
  bool ascii = true;
  EXPECT_FALSE(check_line(line, 2, ascii));
  return tokenize(line, 2, ascii, out);
}

TEST(LineSplitter, SplitsAtLfAndDropsTheCrOfCrlf) {
  const auto lines = split("bmn 1\r\nbar 1\n\nframe at 1");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].text, "bmn 1");
  EXPECT_EQ(lines[0].number, 1u);
  EXPECT_EQ(lines[1].text, "bar 1");
  EXPECT_EQ(lines[2].text, "");
  EXPECT_EQ(lines[3].text, "frame at 1");
  EXPECT_EQ(lines[3].number, 4u);
}

TEST(LineSplitter, NoEmptyLineAfterAFinalNewline) {
  EXPECT_EQ(split("a\nb\n").size(), 2u);
  EXPECT_EQ(split("").size(), 0u);
  EXPECT_EQ(split("\n").size(), 1u);
}

TEST(LineSplitter, SkipsAByteOrderMark) {
  const auto lines = split(
      "\xEF\xBB\xBF"
      "bmn 1\n");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].text, "bmn 1");
}

TEST(LineSplitter, KeepsACrThatIsNotBeforeLf) {
  const auto lines = split("a\rb\nc\r");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].text, "a\rb");
  EXPECT_EQ(lines[1].text, "c\r");  // no LF after it: check_line reports it
}

TEST(CheckLine, AcceptsUtf8AndTabs) {
  bool ascii = true;
  EXPECT_FALSE(check_line("title \"Pas de deux \xC3\xA9t\xC3\xA9 \xE2\x99\xAB \xF0\x9F\x92\x83\"",
                          1, ascii));
  EXPECT_FALSE(ascii);
  EXPECT_FALSE(check_line("\tarms first", 1, ascii));
  EXPECT_TRUE(ascii);
}

TEST(CheckLine, InvalidUtf8GivesLineColumnAndByte) {
  // Column counts code points: "é" is one column.
  auto e = check("# \xC3\xA9\xFF");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos, (SourcePos{3, 4}));
  EXPECT_EQ(e->token, "0xFF");
  EXPECT_NE(e->message.find("invalid UTF-8 byte 0xFF"), std::string::npos);
}

TEST(CheckLine, RejectsEveryKindOfBadSequence) {
  struct Case {
    const char* text;
    std::uint32_t column;
    const char* token;
  };
  const Case cases[] = {
      {"ab\x80", 3, "0x80"},            // lone continuation byte
      {"\xC0\xAF", 1, "0xC0"},          // overlong two-byte form
      {"x\xE0\x80\xAF", 2, "0xE0"},     // overlong three-byte form
      {"\xED\xA0\x80", 1, "0xED"},      // UTF-16 surrogate
      {"\xF4\x90\x80\x80", 1, "0xF4"},  // past U+10FFFF
      {"\xF5\x80\x80\x80", 1, "0xF5"},  // invalid lead byte
      {"abc\xC3", 4, "0xC3"},           // truncated at the end of the line
      {"\xE2\x82", 1, "0xE2"},          // truncated three-byte sequence
      {"\xC3(", 1, "0xC3"},             // lead byte followed by ASCII
  };
  for (const auto& c : cases) {
    auto e = check(c.text);
    ASSERT_TRUE(e) << c.token;
    EXPECT_EQ(e->pos.column, c.column) << c.token;
    EXPECT_EQ(e->token, c.token);
  }
}

TEST(CheckLine, RejectsControlCharacters) {
  auto e = check(std::string_view("ab\0c", 4));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos, (SourcePos{3, 3}));
  EXPECT_EQ(e->token, "0x00");
  EXPECT_NE(e->message.find("NUL"), std::string::npos);

  e = check("x\x01");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos.column, 2u);
  EXPECT_EQ(e->token, "0x01");

  e = check("\x7F");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->token, "0x7F");

  e = check("bar 1\rframe at 1");  // a CR alone is not a line end
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos.column, 6u);
  EXPECT_NE(e->hint.find("CRLF"), std::string::npos);
}

TEST(Tokenize, KindsTextsAndColumns) {
  const auto t = tokens("  head turn left 0.4, tilt left .3  # comment, \"ignored\"");
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(t[0].kind, TokenKind::word);
  EXPECT_EQ(t[0].text, "head");
  EXPECT_EQ(t[0].pos, (SourcePos{1, 3}));
  EXPECT_EQ(t[3].kind, TokenKind::number);
  EXPECT_EQ(t[3].text, "0.4");
  EXPECT_EQ(t[4].kind, TokenKind::comma);
  EXPECT_EQ(t[4].pos.column, 21u);
  EXPECT_EQ(t[7].text, ".3");
  EXPECT_EQ(t[8].kind, TokenKind::end);
  EXPECT_EQ(t[8].pos.column, 35u);  // just past ".3"
}

TEST(Tokenize, ColumnsCountCodePointsAndTabs) {
  const auto t = tokens("\ttitle \"\xC3\xA9t\xC3\xA9\" x");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].pos.column, 2u);  // a tab is one column
  EXPECT_EQ(t[1].kind, TokenKind::string);
  EXPECT_EQ(t[1].pos.column, 8u);
  EXPECT_EQ(t[2].pos.column, 14u);  // "été" is 5 columns with its quotes
}

TEST(Tokenize, MeterSlashAndSignedNumbers) {
  const auto t = tokens("meter 3/4 -0.25 +1 -.5");
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(t[1].text, "3");
  EXPECT_EQ(t[2].kind, TokenKind::slash);
  EXPECT_EQ(t[3].text, "4");
  EXPECT_EQ(t[4].text, "-0.25");
  EXPECT_EQ(t[5].text, "+1");
  EXPECT_EQ(t[6].text, "-.5");
}

TEST(Tokenize, NumberTokensSwallowWhatMakesThemBad) {
  const auto t = tokens("1e309 0x1F 1.2.3 5abc 1e+5");
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(t[0].text, "1e309");
  EXPECT_EQ(t[1].text, "0x1F");
  EXPECT_EQ(t[2].text, "1.2.3");
  EXPECT_EQ(t[3].text, "5abc");
  EXPECT_EQ(t[4].text, "1e+5");
}

TEST(Tokenize, WordsKeepDashesAndUnderscores) {
  const auto t = tokens("right-foot demi-pointe Corps_1 a-");
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[0].text, "right-foot");
  EXPECT_EQ(t[1].text, "demi-pointe");
  EXPECT_EQ(t[2].text, "Corps_1");
  EXPECT_EQ(t[3].text, "a-");
}

TEST(Tokenize, StringsWithEscapes) {
  const auto t = tokens(R"(title "say \"hi\" \\ # not a comment")");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1].kind, TokenKind::string);
  EXPECT_EQ(unescape(t[1].text), R"(say "hi" \ # not a comment)");
  EXPECT_EQ(unescape("\"\""), "");
}

TEST(Tokenize, EmptyAndCommentLinesGiveOnlyEnd) {
  auto t = tokens("   # only a comment");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].kind, TokenKind::end);
  EXPECT_EQ(t[0].pos.column, 4u);
  t = tokens("");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].pos.column, 1u);
}

TEST(Tokenize, UnterminatedString) {
  const auto e = lex_error("title \"Giselle");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos, (SourcePos{2, 7}));
  EXPECT_EQ(e->token, "\"");
  EXPECT_NE(e->message.find("unterminated string"), std::string::npos);
}

TEST(Tokenize, UnknownEscape) {
  const auto e = lex_error(R"(title "a\nb")");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos, (SourcePos{2, 9}));
  EXPECT_EQ(e->token, "\\n");
}

TEST(Tokenize, UnexpectedCharacters) {
  auto e = lex_error("bar 1; frame");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos, (SourcePos{2, 6}));
  EXPECT_EQ(e->token, ";");

  e = lex_error("title \xE2\x80\x9CSwan Lake\xE2\x80\x9D");  // curly quotes
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos.column, 7u);
  EXPECT_EQ(e->token, "\xE2\x80\x9C");
  EXPECT_NE(e->hint.find("straight double quotes"), std::string::npos);

  e = lex_error("\xC3\xA9 x");  // a letter outside ASCII cannot start a keyword
  ASSERT_TRUE(e);
  EXPECT_EQ(e->pos.column, 1u);
  EXPECT_EQ(e->token, "\xC3\xA9");

  e = lex_error("width - 1");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->token, "-");
  EXPECT_EQ(e->pos.column, 7u);
}

TEST(ParseDecimal, AcceptsDecimals) {
  struct Case {
    const char* text;
    double value;
  };
  const Case cases[] = {{"154", 154},
                        {"-0.25", -0.25},
                        {".5", 0.5},
                        {"-.5", -0.5},
                        {"+1", 1},
                        {"007", 7},
                        {"0.1", 0.1},
                        {"2.5", 2.5},
                        {"1.33", 1.33},
                        {"-0", 0},
                        {"12345678901234567890.5", 12345678901234567890.5}};
  for (const auto& c : cases) {
    double v = -99;
    EXPECT_EQ(parse_decimal(c.text, v), NumberError::none) << c.text;
    EXPECT_EQ(v, c.value) << c.text;
  }
  double v = -1;
  parse_decimal("-0", v);
  EXPECT_FALSE(std::signbit(v));
}

TEST(ParseDecimal, RejectsWhatIsNotDecimal) {
  double v = 0;
  EXPECT_EQ(parse_decimal("1e309", v), NumberError::exponent);
  EXPECT_EQ(parse_decimal("1E-3", v), NumberError::exponent);
  EXPECT_EQ(parse_decimal("0x1F", v), NumberError::hexadecimal);
  EXPECT_EQ(parse_decimal("-0X1", v), NumberError::hexadecimal);
  EXPECT_EQ(parse_decimal("5.", v), NumberError::trailing_dot);
  EXPECT_EQ(parse_decimal("1.2.3", v), NumberError::malformed);
  EXPECT_EQ(parse_decimal("5abc", v), NumberError::malformed);
  EXPECT_EQ(parse_decimal("-", v), NumberError::malformed);
  EXPECT_EQ(parse_decimal("", v), NumberError::malformed);
  EXPECT_EQ(parse_decimal("1-2", v), NumberError::malformed);
  EXPECT_EQ(parse_decimal(std::string(33, '9'), v), NumberError::too_long);
  EXPECT_EQ(parse_decimal(std::string(32, '9'), v), NumberError::none);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_FALSE(describe(NumberError::exponent).empty());
}

TEST(ParseDecimal, NonFiniteWords) {
  EXPECT_TRUE(is_non_finite_word("NaN"));
  EXPECT_TRUE(is_non_finite_word("inf"));
  EXPECT_TRUE(is_non_finite_word("Infinity"));
  EXPECT_FALSE(is_non_finite_word("info"));
}

TEST(Lexer, IndentationAndHex) {
  EXPECT_EQ(indentation("  \t x"), 4u);
  EXPECT_EQ(indentation("x"), 0u);
  EXPECT_EQ(hex_byte(0x0A), "0x0A");
  EXPECT_EQ(hex_byte(0xFF), "0xFF");
}

}  // namespace
}  // namespace engine::score
