#include "engine/score/parser.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>

#include "engine/score/lexer.hpp"
#include "engine/score/vocabulary.hpp"

namespace engine::score {

namespace {

// Dancers per score: a corps de ballet fits; frames look dancers up linearly.
constexpr std::size_t kMaxDancers = 100;
// Bar numbers run 1..kMaxBar.
constexpr double kMaxBar = 1000000;

constexpr std::array<Keyword<RotationDir>, 2> kSideDirs{
    {{"left", RotationDir::left}, {"right", RotationDir::right}}};
constexpr std::array<Keyword<RotationDir>, 2> kBendDirs{
    {{"forward", RotationDir::forward}, {"back", RotationDir::back}}};
constexpr std::array<Keyword<int>, 1> kAt{{{"at", 0}}};
constexpr std::array<Keyword<int>, 1> kCount{{{"count", 0}}};
constexpr double kMaxMusicSeconds = 86400.0;  // a recording of at most a day
constexpr std::size_t kMaxMusicMarkers = 10000;
constexpr std::array<Keyword<int>, 1> kVia{{{"via", 0}}};
constexpr std::array<Keyword<int>, 1> kBpm{{{"bpm", 0}}};

std::string quoted(std::string_view s) {
  std::string out = "\"";
  out += s;
  out += '"';
  return out;
}

// Shortest decimal text for a number in a message (`1`, `0.5`, `-0.25`).
std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string lower_ascii(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::string title_from_file(std::string_view file) {
  const std::size_t slash = file.find_last_of("/\\");
  if (slash != std::string_view::npos) file.remove_prefix(slash + 1);
  const std::size_t dot = file.rfind('.');
  if (dot != std::string_view::npos && dot > 0) file = file.substr(0, dot);
  return std::string(file);
}

class Parser {
 public:
  Parser(std::string_view text, std::string_view file) : text_(text), file_(file) {
    score_.file = std::string(file);
    toks_.reserve(32);
  }

  ParseResult run();

 private:
  enum class FrameState : std::uint8_t { none, open, dummy };

  // --- diagnostics ---
  void report(SourcePos pos, std::string_view token, std::string base, std::string expected = {},
              std::string hint = {});
  void report_at(const Token& t, std::string base, std::string expected = {},
                 std::string hint = {}) {
    report(t.pos, t.text, std::move(base), std::move(expected), std::move(hint));
  }

  // --- tokens ---
  const Token& peek(std::size_t k = 0) const {
    const std::size_t i = at_ + k;
    return i < toks_.size() ? toks_[i] : toks_.back();
  }
  const Token& next() {
    const Token& t = peek();
    if (at_ < toks_.size() - 1) ++at_;
    return t;
  }
  bool at_end() const { return peek().kind == TokenKind::end; }
  bool expect_end(std::string_view statement);

  // --- values ---
  // `expected` texts are only turned into strings when an error is reported (the success path
  // does not allocate).
  bool number(std::string_view what, std::string_view expected, double& out);
  template <class Expected>  // Expected: callable returning std::string
  bool number_with(std::string_view what, const Expected& expected, double& out);
  bool number_in(std::string_view what, double lo, double hi, bool lo_open, bool hi_open,
                 double& out, std::string_view expected = {});
  bool integer_in(std::string_view what, double lo, double hi, std::uint32_t& out,
                  std::string_view expected = {});
  template <class T>
  bool keyword(std::span<const Keyword<T>> table, std::string_view what, T& out,
               std::string hint_if_unknown = {});
  bool stave_point(StavePoint& out);

  // --- statements ---
  void line(const Line& l);
  void statement(bool indented);
  void header_statement(StatementWord w, const Token& kw);
  void bar_statement(const Token& kw);
  void frame_statement(const Token& kw);
  bool pose_statement(StatementWord w, const Token& kw);
  bool extremity(Extremity which, const Token& kw);
  bool centre(CentrePart part, const Token& kw);
  bool arms(const Token& kw);
  bool feet(const Token& kw);
  bool effort(const Token& kw);
  void finish_header();
  void music_marker(const Token& kw);  // `music bar N [count C] at T`
  void check_music();                  // the markers against the meter and each other

  std::vector<Statement>& target() {
    if (frame_state_ == FrameState::open) return score_.frames.back().statements;
    if (scratch_.size() > 64) scratch_.clear();
    return scratch_;
  }

  std::string_view text_;
  std::string_view file_;
  Score score_;
  std::vector<Diagnostic> errors_;
  bool stop_ = false;

  std::vector<Token> toks_;
  std::size_t at_ = 0;

  bool seen_statement_ = false;
  bool seen_bmn_ = false;
  bool bmn_missing_ = false;      // the first statement was not `bmn` (already reported)
  bool broken_top_line_ = false;  // an unindented line had an error
  bool frame_before_bar_reported_ = false;
  bool header_done_ = false;  // the first `bar` has been read
  bool have_bar_ = false;
  std::uint32_t bar_ = 0;
  std::uint32_t bar_line_ = 0;
  FrameState frame_state_ = FrameState::none;
  std::vector<Statement> scratch_;  // statements of frames that had errors
  std::size_t frame_lines_ = 0;     // `frame` statements read, with or without errors

  // Header statements seen (line of the first one; 0 = not seen), indexed by StatementWord.
  std::array<std::uint32_t, 9> header_line_{};

  struct LastFrame {
    bool any = false;
    std::uint32_t bar = 0;
    double count = 0.0;
    std::uint32_t line = 0;
  };
  std::vector<LastFrame> last_;  // per dancer (index into header.dancers)
};

void Parser::report(SourcePos pos, std::string_view token, std::string base, std::string expected,
                    std::string hint) {
  if (stop_) return;
  if (errors_.size() == kMaxErrors) {
    Diagnostic& last = errors_.back();
    last.token.clear();
    last.expected.clear();
    last.hint = "fix these and check again";
    last.message = "too many errors: only the first " + std::to_string(kMaxErrors - 1) +
                   " are reported, the rest are suppressed; " + last.hint;
    stop_ = true;
    return;
  }
  Diagnostic d;
  d.file = std::string(file_);
  d.pos = pos;
  d.token = std::string(token);
  d.message = std::move(base);
  if (!expected.empty()) d.message += "; expected " + expected;
  if (!hint.empty()) d.message += "; " + hint;
  d.expected = std::move(expected);
  d.hint = std::move(hint);
  errors_.push_back(std::move(d));
}

bool Parser::expect_end(std::string_view statement) {
  if (at_end()) return true;
  const Token& t = peek();
  report_at(t,
            "unexpected " + quoted(t.text) + " after the " + std::string(statement) + " statement",
            "the end of the line", "a comment starts with #");
  return false;
}

bool Parser::number(std::string_view what, std::string_view expected, double& out) {
  return number_with(
      what, [&] { return std::string(expected); }, out);
}

template <class Expected>
bool Parser::number_with(std::string_view what, const Expected& expected, double& out) {
  const Token& t = peek();
  if (t.kind == TokenKind::number) {
    const NumberError e = parse_decimal(t.text, out);
    if (e == NumberError::none) {
      next();
      return true;
    }
    report_at(t, "invalid number " + quoted(t.text) + " for " + std::string(what), expected(),
              std::string(describe(e)));
    return false;
  }
  if (t.kind == TokenKind::end) {
    report_at(t, "missing " + std::string(what), expected());
  } else if (t.kind == TokenKind::word && is_non_finite_word(t.text)) {
    report_at(t, quoted(t.text) + " is not a number (" + std::string(what) + ")", expected(),
              "numbers are decimal and finite; nan and inf are not allowed");
  } else {
    report_at(t, "expected " + std::string(what) + ", found " + quoted(t.text), expected());
  }
  return false;
}

bool Parser::number_in(std::string_view what, double lo, double hi, bool lo_open, bool hi_open,
                       double& out, std::string_view expected_text) {
  auto expected = [&] {
    if (!expected_text.empty()) return std::string(expected_text);
    std::string e = "a number ";
    e += lo_open ? "greater than " + number_text(lo) : "from " + number_text(lo);
    e += hi_open ? " up to but not including " + number_text(hi) : " to " + number_text(hi);
    return e;
  };
  const Token& t = peek();
  double v = 0.0;
  if (!number_with(what, expected, v)) return false;
  const bool below = lo_open ? !(v > lo) : !(v >= lo);
  const bool above = hi_open ? !(v < hi) : !(v <= hi);
  if (below || above) {
    report_at(t, std::string(what) + " " + std::string(t.text) + " is out of range", expected());
    return false;
  }
  out = v;
  return true;
}

bool Parser::integer_in(std::string_view what, double lo, double hi, std::uint32_t& out,
                        std::string_view expected_text) {
  auto expected = [&] {
    if (!expected_text.empty()) return std::string(expected_text);
    return "a whole number from " + number_text(lo) + " to " + number_text(hi);
  };
  const Token& t = peek();
  double v = 0.0;
  if (!number_with(what, expected, v)) return false;
  if (std::floor(v) != v) {
    report_at(t, std::string(what) + " " + std::string(t.text) + " is not a whole number",
              expected());
    return false;
  }
  if (v < lo || v > hi) {
    report_at(t, std::string(what) + " " + std::string(t.text) + " is out of range", expected());
    return false;
  }
  out = static_cast<std::uint32_t>(v);
  return true;
}

template <class T>
bool Parser::keyword(std::span<const Keyword<T>> table, std::string_view what, T& out,
                     std::string hint_if_unknown) {
  const Token& t = peek();
  auto expected = [&] {
    return table.size() == 1 ? quoted(table[0].word) : "one of " + join_words(words_of(table));
  };
  if (t.kind == TokenKind::end) {
    report_at(t, "missing " + std::string(what), expected());
    return false;
  }
  if (t.kind == TokenKind::word) {
    if (auto v = lookup(table, t.text)) {
      out = *v;
      next();
      return true;
    }
    std::string hint = std::move(hint_if_unknown);
    const std::string close = closest_match(std::string(t.text), words_of(table));
    if (!close.empty()) hint = "did you mean " + quoted(close) + "?";
    report_at(t, "unknown " + std::string(what) + " " + quoted(t.text), expected(), hint);
    return false;
  }
  report_at(t, "expected " + std::string(what) + ", found " + quoted(t.text), expected(),
            std::move(hint_if_unknown));
  return false;
}

bool Parser::stave_point(StavePoint& out) {
  return number_in("height", 1, 6, false, false, out.height,
                   "a stave height from 1 (floor) to 6 (full reach above the head)") &&
         number_in("width", -1, 1, false, false, out.width,
                   "a width from -1 to 1 (fraction of the limb's lateral reach)") &&
         keyword(depth_words(), "depth", out.depth);
}

ParseResult Parser::run() {
  ParseResult result;
  if (text_.size() > kMaxBytes) {
    report(SourcePos{1, 1}, {},
           "the score is " + std::to_string(text_.size()) + " bytes long, more than the limit",
           "at most " + std::to_string(kMaxBytes) + " bytes (4 MiB) of score text",
           "split the score into several files");
    result.errors = std::move(errors_);
    return result;
  }
  LineSplitter lines(text_);
  Line l;
  while (!stop_ && lines.next(l)) line(l);
  const std::uint32_t last_line = std::max<std::uint32_t>(1, lines.lines_read());

  if (!stop_ && !seen_statement_ && errors_.empty()) {
    report(SourcePos{1, 1}, {}, "the score is empty", "\"bmn 1\" as the first statement",
           "a score starts with the line: bmn 1");
  } else if (!stop_ && frame_lines_ == 0 && errors_.empty()) {
    report(SourcePos{last_line, 1}, {}, "the score has no frames",
           "at least one \"frame at COUNT\" after a \"bar N\" line",
           "a score notates at least one key pose");
  }
  finish_header();
  if (errors_.empty()) {
    if (score_.header.title_pos.line == 0) score_.header.title = title_from_file(file_);
    if (!score_.header.tempo.bpm && !score_.header.tempo.word) {
      score_.header.tempo.word = TempoWord::moderate;
    }
    result.score = std::move(score_);
  } else {
    result.errors = std::move(errors_);
  }
  return result;
}

void Parser::finish_header() {
  if (header_done_) return;
  header_done_ = true;
  check_music();
  auto& dancers = score_.header.dancers;
  if (dancers.empty()) dancers.push_back(DancerDecl{"A", "A", SourcePos{}});
  last_.assign(dancers.size(), LastFrame{});
}

void Parser::line(const Line& l) {
  if (l.text.size() > kMaxLineLength) {
    report(SourcePos{l.number, 1}, {},
           "line is " + std::to_string(l.text.size()) + " bytes long, more than the limit",
           "at most " + std::to_string(kMaxLineLength) + " bytes per line", "the line is skipped");
    if (indentation(l.text) == 0) {
      frame_state_ = FrameState::dummy;
      broken_top_line_ = true;
    }
    return;
  }
  bool ascii = true;
  std::optional<LexError> e = check_line(l.text, l.number, ascii);
  if (!e) e = tokenize(l.text, l.number, ascii, toks_);
  if (e) {
    report(e->pos, e->token, std::move(e->message), std::move(e->expected), std::move(e->hint));
    if (indentation(l.text) == 0) {
      frame_state_ = FrameState::dummy;
      broken_top_line_ = true;
    }
    return;
  }
  if (toks_.front().kind == TokenKind::end) return;  // blank or comment only
  at_ = 0;
  const bool indented = indentation(l.text) > 0;
  const std::size_t before = errors_.size();
  statement(indented);
  if (!indented && errors_.size() != before) broken_top_line_ = true;
}

void Parser::statement(bool indented) {
  const Token& kw = next();
  const bool first = !seen_statement_;
  seen_statement_ = true;
  if (kw.kind != TokenKind::word) {
    report_at(kw, "expected a statement, found " + quoted(kw.text),
              indented ? "a pose statement such as right-hand or arms"
                       : "a statement keyword such as bmn, bar or frame");
    return;
  }
  const auto w = lookup(statement_words(), kw.text);
  if (first && !(w && *w == StatementWord::bmn)) {
    report_at(kw, "the score must start with \"bmn 1\", found " + quoted(kw.text), "\"bmn 1\"",
              "add the line: bmn 1");
    bmn_missing_ = true;  // one such error is enough: a later `bmn` is not reported again
    return;
  }
  if (!w) {
    std::vector<std::string> words;
    for (const auto& k : statement_words()) {
      if (indented == is_pose_statement(k.value)) words.emplace_back(k.word);
    }
    std::string hint;
    std::string close = closest_match(std::string(kw.text), words);
    if (close.empty()) close = closest_match(std::string(kw.text), words_of(statement_words()));
    if (!close.empty()) hint = "did you mean " + quoted(close) + "?";
    report_at(
        kw, "unknown statement " + quoted(kw.text),
        (indented ? "a pose statement: " : "a header or timeline statement: ") + join_words(words),
        std::move(hint));
    return;
  }
  if (is_pose_statement(*w)) {
    if (!indented) {
      report_at(kw, quoted(kw.text) + " outside a frame",
                "a pose statement indented under a \"frame\" line",
                "indent it under a \"frame at COUNT\" line");
      return;
    }
    if (frame_state_ == FrameState::none) {
      report_at(kw, quoted(kw.text) + " outside a frame",
                "a \"frame at COUNT\" line before the pose statements",
                "add a frame line above it");
      return;
    }
    pose_statement(*w, kw);
    return;
  }
  if (indented) {
    report_at(kw, quoted(kw.text) + " is indented, but only pose statements are",
              "\"" + std::string(kw.text) + "\" at the start of the line",
              "remove the indentation");
    return;
  }
  frame_state_ = FrameState::none;
  if (is_header_statement(*w)) {
    header_statement(*w, kw);
  } else if (*w == StatementWord::bar) {
    bar_statement(kw);
  } else {
    frame_statement(kw);
  }
}

void Parser::header_statement(StatementWord w, const Token& kw) {
  Header& h = score_.header;
  const std::string word = lower_ascii(kw.text);
  if (w == StatementWord::bmn) {
    if (seen_bmn_ || bmn_missing_) {
      if (!bmn_missing_) {
        report_at(kw, "\"bmn\" again", "a single \"bmn 1\", as the first statement");
      }
      bmn_missing_ = false;
      seen_bmn_ = true;
      return;
    }
    seen_bmn_ = true;
    const Token& t = peek();
    double v = 0.0;
    if (!number("format version", "1", v)) return;
    if (v != 1.0) {
      report_at(t, "unsupported version " + quoted(t.text), "1",
                "this program reads BMN text version 1");
      return;
    }
    h.version = 1;
    expect_end("bmn");
    return;
  }
  if (header_done_) {
    report_at(kw, quoted(word) + " after the first bar",
              "header statements before the first \"bar\"", "move it above the first bar line");
    return;
  }
  auto& seen = header_line_[static_cast<std::size_t>(w)];
  const bool marker = w == StatementWord::music && peek().kind == TokenKind::word &&
                      iequals(peek().text, "bar");
  if (w == StatementWord::music && marker) {  // markers may repeat; `music at` may not
    music_marker(kw);
    return;
  }
  if (w != StatementWord::dancer && seen != 0) {
    report_at(kw, "second " + quoted(word) + " statement", "at most one",
              "the first is at line " + std::to_string(seen));
    return;
  }
  if (seen == 0) seen = kw.pos.line;
  switch (w) {
    case StatementWord::title: {
      const Token& t = peek();
      if (t.kind != TokenKind::string) {
        report_at(t, t.kind == TokenKind::end ? "missing title" : "title must be a string",
                  "a string in double quotes, as in title \"Port de bras\"");
        return;
      }
      next();
      h.title = unescape(t.text);
      h.title_pos = kw.pos;
      expect_end("title");
      return;
    }
    case StatementWord::style:
      if (keyword(style_words(), "style", h.style)) {
        h.style_pos = kw.pos;
        expect_end("style");
      }
      return;
    case StatementWord::turnout: {
      double v = 0;
      if (number_in("turnout", 0, 90, false, false, v, "degrees from 0 to 90")) {
        h.turnout = v;
        h.turnout_pos = kw.pos;
        expect_end("turnout");
      }
      return;
    }
    case StatementWord::rounded: {
      double v = 0;
      if (number_in("rounded", 120, 180, false, false, v,
                    "an elbow angle in degrees from 120 to 180")) {
        h.rounded = v;
        h.rounded_pos = kw.pos;
        expect_end("rounded");
      }
      return;
    }
    case StatementWord::tempo: {
      const Token& t = peek();
      Tempo tempo;
      tempo.pos = kw.pos;
      if (t.kind == TokenKind::number ||
          (t.kind == TokenKind::word && is_non_finite_word(t.text))) {
        double v = 0;
        if (!number_in("tempo", 20, 300, false, false, v, "beats per minute from 20 to 300"))
          return;
        int unused = 0;
        if (!keyword(std::span<const Keyword<int>>(kBpm), "unit", unused)) return;
        tempo.bpm = v;
      } else {
        TempoWord tw{};
        if (!keyword(tempo_words(), "tempo", tw, "or give beats per minute, as in tempo 66 bpm")) {
          return;
        }
        tempo.word = tw;
      }
      h.tempo = tempo;
      expect_end("tempo");
      return;
    }
    case StatementWord::meter: {
      Meter m;
      m.pos = kw.pos;
      if (!integer_in("meter counts", 1, 16, m.counts, "N/M with N a whole number from 1 to 16")) {
        return;
      }
      if (peek().kind != TokenKind::slash) {
        report_at(peek(),
                  peek().kind == TokenKind::end ? "missing \"/\" in the meter"
                                                : "expected \"/\", found " + quoted(peek().text),
                  "N/M, as in meter 3/4");
        return;
      }
      next();
      const Token& t = peek();
      if (!integer_in("meter unit", 1, 16, m.unit, "M one of 1, 2, 4, 8, 16")) return;
      if ((m.unit & (m.unit - 1)) != 0) {
        report_at(t, "meter unit " + std::string(t.text) + " is not a note value",
                  "M one of 1, 2, 4, 8, 16");
        return;
      }
      h.meter = m;
      expect_end("meter");
      return;
    }
    case StatementWord::music: {
      int unused = 0;
      if (!keyword(std::span<const Keyword<int>>(kAt), "\"at\"", unused,
                   "write music at SECONDS, or music bar N [count C] at SECONDS")) {
        return;
      }
      double t = 0;
      if (!number_in("music offset", 0, kMaxMusicSeconds, false, false, t,
                     "seconds of the recording from 0 to 86400")) {
        return;
      }
      if (!expect_end("music")) return;
      h.music.offset = t;
      h.music.offset_pos = kw.pos;
      return;
    }
    case StatementWord::dancer: {
      const Token& t = peek();
      if (t.kind != TokenKind::word) {
        report_at(
            t,
            t.kind == TokenKind::end ? "missing dancer id" : "invalid dancer id " + quoted(t.text),
            "an id of a letter then letters, digits, _ or -, as in dancer A \"Odette\"");
        return;
      }
      for (const auto& d : h.dancers) {
        if (d.id == t.text) {
          report_at(t, "dancer " + quoted(t.text) + " declared twice", "a new dancer id",
                    "the first declaration is at line " + std::to_string(d.pos.line));
          return;
        }
      }
      if (h.dancers.size() >= kMaxDancers) {
        report_at(t, "too many dancers", "at most " + std::to_string(kMaxDancers) + " per score");
        return;
      }
      next();
      DancerDecl d;
      d.id = std::string(t.text);
      d.pos = kw.pos;
      if (peek().kind == TokenKind::string) {
        d.name = unescape(next().text);
      } else {
        d.name = d.id;
      }
      if (!expect_end("dancer")) return;
      h.dancers.push_back(std::move(d));
      return;
    }
    default:
      return;
  }
}

void Parser::music_marker(const Token& kw) {
  auto& markers = score_.header.music.markers;
  if (markers.size() >= kMaxMusicMarkers) {
    report_at(kw, "too many music markers",
              "at most " + std::to_string(kMaxMusicMarkers) + " per score");
    return;
  }
  next();  // `bar`
  MusicMarker m;
  m.pos = kw.pos;
  if (!integer_in("bar number", 1, kMaxBar, m.bar)) return;
  if (peek().kind == TokenKind::word && iequals(peek().text, "count")) {
    int unused = 0;
    keyword(std::span<const Keyword<int>>(kCount), "\"count\"", unused);
    m.count_pos = peek().pos;
    if (!number_in("count", 1, 1e6, false, true, m.count, "a count from 1, as in count 2.5"))
      return;
  }
  int unused = 0;
  if (!keyword(std::span<const Keyword<int>>(kAt), "\"at\"", unused,
               "write music bar N [count C] at SECONDS, as in music bar 9 at 28.1")) {
    return;
  }
  m.time_pos = peek().pos;
  if (!number_in("music time", 0, kMaxMusicSeconds, false, false, m.time,
                 "seconds of the recording from 0 to 86400")) {
    return;
  }
  if (!expect_end("music")) return;
  markers.push_back(m);
}

void Parser::check_music() {
  const auto& h = score_.header;
  const double counts = h.meter.counts;
  double prev_beat = 0.0, prev_time = h.music.offset;
  std::string prev = "bar 1 count 1 (the music offset, at " + number_text(prev_time) + " s)";
  for (const MusicMarker& m : h.music.markers) {
    const std::string name = "bar " + std::to_string(m.bar) + " count " + number_text(m.count);
    if (!(m.count < counts + 1.0)) {
      report(m.count_pos, number_text(m.count),
             "count " + number_text(m.count) + " of a music marker is out of range",
             "a count from 1 up to but not including " + number_text(counts + 1.0) + " in a " +
                 std::to_string(h.meter.counts) + "/" + std::to_string(h.meter.unit) + " bar");
      return;
    }
    const double beat = (m.bar - 1.0) * counts + (m.count - 1.0);
    if (!(beat > prev_beat)) {
      report(m.pos, "music", "the music marker at " + name + " is not after " + prev,
             "markers later in the score than the one before",
             "give the markers in the order of the score");
      return;
    }
    if (!(m.time > prev_time)) {
      report(m.time_pos, number_text(m.time),
             "the music marker at " + name + " (" + number_text(m.time) +
                 " s) is not later in the recording than " + prev,
             "a time after " + number_text(prev_time) + " s");
      return;
    }
    const double bpm = 60.0 * (beat - prev_beat) / (m.time - prev_time);
    if (bpm < 20.0 || bpm > 300.0) {
      report(m.time_pos, number_text(m.time),
             "the music marker at " + name + " makes the tempo since " + prev + " " +
                 number_text(std::round(bpm * 10.0) / 10.0) + " bpm",
             "markers that keep the tempo from 20 to 300 bpm",
             "check the marker's bar, count and time");
      return;
    }
    prev_beat = beat;
    prev_time = m.time;
    prev = name + " (at " + number_text(m.time) + " s, line " + std::to_string(m.pos.line) + ")";
  }
}

void Parser::bar_statement(const Token& kw) {
  finish_header();
  const bool had_bar = have_bar_;
  have_bar_ = true;
  const Token& t = peek();
  std::uint32_t n = 0;
  if (!integer_in("bar number", 1, kMaxBar, n)) return;
  if (had_bar && n <= bar_) {
    report_at(t, "bar " + std::string(t.text) + " after bar " + std::to_string(bar_),
              "a bar number greater than " + std::to_string(bar_),
              "bar numbers increase (bar " + std::to_string(bar_) + " is at line " +
                  std::to_string(bar_line_) + ")");
    return;
  }
  if (!expect_end("bar")) return;
  bar_ = n;
  bar_line_ = kw.pos.line;
  score_.bars.push_back(Bar{n, kw.pos});
}

void Parser::frame_statement(const Token& kw) {
  frame_state_ = FrameState::dummy;
  finish_header();
  ++frame_lines_;
  if (frame_lines_ > kMaxFrames) {
    if (frame_lines_ == kMaxFrames + 1) {
      report_at(kw, "more than " + std::to_string(kMaxFrames) + " frames",
                "at most " + std::to_string(kMaxFrames) + " frames per score, all dancers together",
                "split the score into several files");
    }
    return;
  }
  if (!have_bar_) {
    // Once per score, and not when an earlier top-level line was broken (it may have been the
    // `bar` line): one cause, one error.
    if (!frame_before_bar_reported_ && !broken_top_line_) {
      report_at(kw, "\"frame\" before the first bar", "a \"bar N\" line before the first frame",
                "add the line: bar 1");
    }
    frame_before_bar_reported_ = true;
    return;
  }
  const auto& dancers = score_.header.dancers;
  // `frame [ID] at COUNT`: the id is absent when the next word is `at` and is not itself followed
  // by `at` (a dancer may be called "at").
  const Token* id = nullptr;
  if (peek().kind == TokenKind::word &&
      !(iequals(peek().text, "at") &&
        !(peek(1).kind == TokenKind::word && iequals(peek(1).text, "at")))) {
    id = &next();
  }
  int unused = 0;
  if (!keyword(std::span<const Keyword<int>>(kAt), "\"at\"", unused,
               "write frame [DANCER] at COUNT, as in frame at 1")) {
    return;
  }
  const Token& count_tok = peek();
  double count = 0;
  const double hi = score_.header.meter.counts + 1.0;
  auto expected = [&] {
    return "a count from 1 up to but not including " + number_text(hi) + " in a " +
           std::to_string(score_.header.meter.counts) + "/" +
           std::to_string(score_.header.meter.unit) + " bar";
  };
  if (!number_with("count", expected, count)) return;
  if (!(count >= 1.0 && count < hi)) {
    report_at(count_tok, "count " + std::string(count_tok.text) + " is out of range", expected());
    return;
  }
  if (!expect_end("frame")) return;

  std::size_t d = dancers.size();
  if (id) {
    for (std::size_t i = 0; i < dancers.size(); ++i) {
      if (dancers[i].id == id->text) d = i;
    }
    if (d == dancers.size()) {
      std::vector<std::string> ids;
      for (const auto& x : dancers) ids.push_back(x.id);
      std::string hint;
      const std::string close = closest_match(std::string(id->text), ids);
      if (!close.empty()) {
        hint = "did you mean " + quoted(close) + "?";
      } else if (dancers.size() == 1 && dancers[0].pos.line == 0) {
        hint = "no dancer is declared, so the only dancer is \"A\"; declare others with dancer ID";
      } else {
        hint = "declare it in the header with dancer " + std::string(id->text);
      }
      report_at(*id, "unknown dancer " + quoted(id->text), "one of " + join_words(ids), hint);
      return;
    }
  } else if (dancers.size() == 1) {
    d = 0;
  } else {
    std::vector<std::string> ids;
    for (const auto& x : dancers) ids.push_back(x.id);
    report_at(kw, "the frame does not name a dancer", "one of " + join_words(ids),
              "with several dancers each frame names one, as in frame " + ids[0] + " at 1");
    return;
  }
  LastFrame& last = last_[d];
  if (last.any && (bar_ < last.bar || (bar_ == last.bar && !(count > last.count)))) {
    report_at(count_tok,
              "frame of dancer " + quoted(dancers[d].id) + " at bar " + std::to_string(bar_) +
                  " count " + std::string(count_tok.text) + " is not after its previous frame",
              "a time after bar " + std::to_string(last.bar) + " count " + number_text(last.count) +
                  " (line " + std::to_string(last.line) + ")",
              "the frames of one dancer are in time order");
    return;
  }
  last = LastFrame{true, bar_, count, kw.pos.line};
  Frame f;
  f.dancer = dancers[d].id;
  f.bar = bar_;
  f.count = count;
  f.pos = kw.pos;
  f.statements.reserve(8);
  score_.frames.push_back(std::move(f));
  frame_state_ = FrameState::open;
}

bool Parser::pose_statement(StatementWord w, const Token& kw) {
  switch (w) {
    case StatementWord::right_hand:
      return extremity(Extremity::right_hand, kw);
    case StatementWord::left_hand:
      return extremity(Extremity::left_hand, kw);
    case StatementWord::right_foot:
      return extremity(Extremity::right_foot, kw);
    case StatementWord::left_foot:
      return extremity(Extremity::left_foot, kw);
    case StatementWord::right_elbow:
    case StatementWord::left_elbow:
    case StatementWord::right_knee:
    case StatementWord::left_knee: {
      BendSign b;
      b.which = *lookup(bend_words(), kw.text);
      b.pos = kw.pos;
      if (!stave_point(b.point) || !expect_end(lower_ascii(kw.text))) return false;
      target().emplace_back(b);
      return true;
    }
    case StatementWord::head:
      return centre(CentrePart::head, kw);
    case StatementWord::body:
      return centre(CentrePart::body, kw);
    case StatementWord::pelvis:
      return centre(CentrePart::pelvis, kw);
    case StatementWord::square: {
      if (!expect_end("square")) return false;
      auto& out = target();
      for (CentrePart p : {CentrePart::head, CentrePart::body, CentrePart::pelvis}) {
        CentreSign c;
        c.part = p;
        c.square = true;
        c.pos = kw.pos;
        out.emplace_back(std::move(c));
      }
      return true;
    }
    case StatementWord::arms:
      return arms(kw);
    case StatementWord::feet:
      return feet(kw);
    case StatementWord::plie: {
      PlieSign s;
      s.pos = kw.pos;
      if (!keyword(plie_words(), "plie depth", s.depth) || !expect_end("plie")) return false;
      target().emplace_back(s);
      return true;
    }
    case StatementWord::releve: {
      ReleveSign s;
      s.pos = kw.pos;
      if (!keyword(releve_words(), "releve height", s.height) || !expect_end("releve"))
        return false;
      target().emplace_back(s);
      return true;
    }
    case StatementWord::elevation: {
      ElevationSign s;
      s.pos = kw.pos;
      if (!number_in("elevation", 0, 200, true, false, s.cm,
                     "centimetres above the floor, greater than 0 and at most 200") ||
          !expect_end("elevation")) {
        return false;
      }
      target().emplace_back(s);
      return true;
    }
    case StatementWord::path: {
      PathSign s;
      s.pos = kw.pos;
      int unused = 0;
      if (!keyword(extremity_words(), "extremity", s.which) ||
          !keyword(std::span<const Keyword<int>>(kVia), "\"via\"", unused,
                   "write path EXTREMITY via H W DEPTH") ||
          !stave_point(s.via) || !expect_end("path")) {
        return false;
      }
      target().emplace_back(s);
      return true;
    }
    case StatementWord::turn: {
      TurnSign s;
      s.pos = kw.pos;
      if (!integer_in("number of turns", 1, 8, s.turns) ||
          !keyword(side_words(), "turn direction", s.dir) || !expect_end("turn")) {
        return false;
      }
      target().emplace_back(s);
      return true;
    }
    case StatementWord::facing: {
      FacingSign s;
      s.pos = kw.pos;
      if (!keyword(facing_words(), "facing direction", s.facing) || !expect_end("facing")) {
        return false;
      }
      target().emplace_back(s);
      return true;
    }
    case StatementWord::location: {
      LocationSign s;
      s.pos = kw.pos;
      if (!number_in("location x", -50, 50, false, false, s.x, "metres from -50 to 50") ||
          !number_in("location z", -50, 50, false, false, s.z, "metres from -50 to 50") ||
          !expect_end("location")) {
        return false;
      }
      target().emplace_back(s);
      return true;
    }
    case StatementWord::effort:
      return effort(kw);
    default:
      return false;
  }
}

bool Parser::extremity(Extremity which, const Token& kw) {
  ExtremitySign s;
  s.which = which;
  s.pos = kw.pos;
  if (!stave_point(s.point)) return false;
  const bool foot = which == Extremity::right_foot || which == Extremity::left_foot;
  static const std::vector<std::string> kFootWords{"support", "flat", "demi-pointe", "pointe",
                                                   "touch"};
  static const std::vector<std::string> kHandWords{"on-hip", "on-shoulder"};
  const std::vector<std::string>& mine = foot ? kFootWords : kHandWords;
  auto mine_list = [&] { return "one of " + join_words(mine); };
  const Token* support_tok = nullptr;
  const Token* kind_tok = nullptr;  // the foot's floor contact, or the hand's contact
  while (!at_end()) {
    const Token& t = peek();
    if (t.kind != TokenKind::word) {
      report_at(t, "expected a contact, found " + quoted(t.text), mine_list());
      return false;
    }
    const auto c = lookup(contact_words(), t.text);
    if (!c) {
      std::string hint;
      const std::string close = closest_match(std::string(t.text), mine);
      if (!close.empty()) hint = "did you mean " + quoted(close) + "?";
      report_at(t,
                std::string("unknown ") + (foot ? "foot" : "hand") + " contact " + quoted(t.text),
                mine_list(), hint);
      return false;
    }
    if (is_foot_contact(*c) != foot) {
      report_at(
          t,
          std::string(foot ? "hand" : "foot") + " contact " + quoted(t.text) + " on " +
              quoted(lower_ascii(kw.text)),
          mine_list(),
          foot ? "on-hip and on-shoulder are for right-hand and left-hand"
               : "support, flat, demi-pointe, pointe and touch are for right-foot and left-foot");
      return false;
    }
    if (*c == ContactWord::support) {
      if (support_tok) {
        report_at(t, "\"support\" given twice", "at most one \"support\"");
        return false;
      }
      if (s.foot_contact == FootContact::touch) {
        report_at(t, "\"support\" with \"touch\"", "either support or touch",
                  "a tendu (touch) bears no weight");
        return false;
      }
      support_tok = &t;
      s.support = true;
    } else {
      if (kind_tok) {
        report_at(t, "second contact " + quoted(t.text) + " after " + quoted(kind_tok->text),
                  foot ? "at most one of flat, demi-pointe, pointe, touch"
                       : "at most one of on-hip, on-shoulder",
                  "a contact says how the extremity touches; give one");
        return false;
      }
      if (*c == ContactWord::touch && s.support) {
        report_at(t, "\"touch\" with \"support\"", "either support or touch",
                  "a tendu (touch) bears no weight");
        return false;
      }
      kind_tok = &t;
      if (foot) {
        s.foot_contact = to_foot_contact(*c);
      } else {
        s.hand_contact = to_hand_contact(*c);
      }
    }
    next();
  }
  target().emplace_back(s);
  return true;
}

bool Parser::centre(CentrePart part, const Token& kw) {
  CentreSign s;
  s.part = part;
  s.pos = kw.pos;
  const std::string part_word = lower_ascii(kw.text);
  if (peek().kind == TokenKind::word && iequals(peek().text, "square")) {
    next();
    if (!at_end()) {
      report_at(peek(), "unexpected " + quoted(peek().text) + " after \"" + part_word + " square\"",
                "the end of the line", "square resets all rotations of the part; it takes none");
      return false;
    }
    s.square = true;
    target().emplace_back(std::move(s));
    return true;
  }
  static constexpr std::array<Keyword<int>, 4> kFirst{
      {{"tilt", 0}, {"turn", 1}, {"bend", 2}, {"square", 3}}};
  std::array<bool, 3> seen{};
  bool first = true;
  for (;;) {
    const Token& kind_tok = peek();
    RotationKind kind{};
    if (first) {
      int k = 0;
      if (!keyword(std::span<const Keyword<int>>(kFirst), "rotation", k)) return false;
      kind = static_cast<RotationKind>(k);
    } else if (!keyword(rotation_words(), "rotation", kind)) {
      return false;
    }
    first = false;
    if (seen[static_cast<std::size_t>(kind)]) {
      report_at(kind_tok, "second " + quoted(kind_tok.text) + " in one " + part_word + " statement",
                "each of tilt, turn, bend at most once", "give the rotation once, with its amount");
      return false;
    }
    seen[static_cast<std::size_t>(kind)] = true;
    Rotation r;
    r.kind = kind;
    r.pos = kind_tok.pos;
    const bool bend = kind == RotationKind::bend;
    if (!keyword(bend ? std::span<const Keyword<RotationDir>>(kBendDirs)
                      : std::span<const Keyword<RotationDir>>(kSideDirs),
                 bend                         ? "bend direction"
                 : kind == RotationKind::tilt ? "tilt direction"
                                              : "turn direction",
                 r.dir)) {
      return false;
    }
    const Token& a = peek();
    if (a.kind == TokenKind::number || (a.kind == TokenKind::word && is_non_finite_word(a.text))) {
      double v = 0;
      if (!number_in("rotation amount", 0, 1, false, false, v,
                     "an amount from 0 to 1 (fraction of the joint's range)")) {
        return false;
      }
      r.amount = v;
    }
    s.rotations.push_back(r);
    if (at_end()) break;
    if (peek().kind != TokenKind::comma) {
      report_at(peek(), "unexpected " + quoted(peek().text) + " in the " + part_word + " statement",
                "a comma and another rotation, or the end of the line",
                "rotations are separated by commas, as in head turn left 0.4, tilt left 0.3");
      return false;
    }
    next();
  }
  target().emplace_back(std::move(s));
  return true;
}

bool Parser::arms(const Token& kw) {
  const Style style = score_.header.style;
  const Token& t = peek();
  auto all_names = [&] {
    std::vector<std::string> names;
    for (const auto& a : arm_names(style)) names.emplace_back(a.word);
    return names;
  };
  auto expected = [&] {
    return "an arm position of the " + std::string(style_name(style)) +
           " style: " + join_words(all_names());
  };
  if (t.kind != TokenKind::word) {
    report_at(t,
              t.kind == TokenKind::end ? "missing arm position"
                                       : "expected an arm position, found " + quoted(t.text),
              expected());
    return false;
  }
  const auto entry = lookup_arm(style, t.text);
  const std::string word = lower_ascii(t.text);
  if (!entry) {
    if (auto other = style_using_arm_name(t.text, style)) {
      const auto meaning = lookup_arm(*other, t.text);
      const auto mine = arm_name_for(style, meaning->position);
      std::string hint = "the score's style is " + std::string(style_name(style));
      if (mine) hint = "in " + std::string(style_name(style)) + " say " + std::string(*mine);
      const char* article = *other == Style::rad ? " is an " : " is a ";
      report_at(t, quoted(word) + article + std::string(style_display_name(*other)) + " name",
                expected(), hint);
      return false;
    }
    std::string hint;
    const std::string close = closest_match(std::string(t.text), all_names());
    if (!close.empty()) hint = "did you mean " + quoted(close) + "?";
    report_at(t, "unknown arm position " + quoted(t.text), expected(), hint);
    return false;
  }
  next();
  ArmsSign s;
  s.position = entry->position;
  s.name = word;
  s.pos = kw.pos;
  const ArmSide rule = arm_side_rule(entry->position);
  const Token& side_tok = peek();
  if (side_tok.kind == TokenKind::end) {
    if (rule == ArmSide::required) {
      report_at(side_tok, "missing side for " + quoted(word), "right or left (the forward arm)",
                "an arabesque names its forward arm, as in arms " + word + " right");
      return false;
    }
    if (rule == ArmSide::optional) s.side = Side::right;
  } else {
    if (rule == ArmSide::none) {
      if (side_tok.kind == TokenKind::word && lookup(side_words(), side_tok.text)) {
        report_at(side_tok,
                  "side " + quoted(side_tok.text) + " on the symmetric position " + quoted(word),
                  "the end of the line", "only third, fourth and arabesque positions take a side");
      } else {
        expect_end("arms");
      }
      return false;
    }
    Side side{};
    if (!keyword(side_words(), "side", side) || !expect_end("arms")) return false;
    s.side = side;
  }
  target().emplace_back(std::move(s));
  return true;
}

bool Parser::feet(const Token& kw) {
  FeetSign s;
  s.pos = kw.pos;
  if (!keyword(feet_words(), "feet position", s.position)) return false;
  const bool sided = s.position != FeetPosition::first && s.position != FeetPosition::second;
  const Token& t = peek();
  if (t.kind == TokenKind::end) {
    if (sided) s.side = Side::right;
  } else {
    if (!sided) {
      if (t.kind == TokenKind::word && lookup(side_words(), t.text)) {
        report_at(t, "side " + quoted(t.text) + " on feet " + lower_ascii(toks_[1].text),
                  "the end of the line",
                  "first and second position are symmetric; third to fifth name the front foot");
      } else {
        expect_end("feet");
      }
      return false;
    }
    Side side{};
    if (!keyword(side_words(), "front foot", side) || !expect_end("feet")) return false;
    s.side = side;
  }
  target().emplace_back(s);
  return true;
}

bool Parser::effort(const Token& kw) {
  EffortSign s;
  s.pos = kw.pos;
  if (at_end()) {
    report_at(peek(), "missing effort factor", "one or more of weight W, time T, space S",
              "as in effort weight 0.5 time -1");
    return false;
  }
  while (!at_end()) {
    const Token& f = peek();
    EffortFactor factor{};
    if (!keyword(effort_words(), "effort factor", factor)) return false;
    std::optional<double>& slot = factor == EffortFactor::weight ? s.weight
                                  : factor == EffortFactor::time ? s.time
                                                                 : s.space;
    if (slot) {
      report_at(f, quoted(f.text) + " given twice in one effort statement",
                "each of weight, time, space at most once");
      return false;
    }
    double v = 0;
    const std::string what = lower_ascii(f.text);
    if (!number_in(what, -1, 1, false, false, v, "a value from -1 to 1")) return false;
    slot = v;
  }
  target().emplace_back(s);
  return true;
}

}  // namespace

ParseResult parse(std::string_view text, std::string_view file_name) {
  return Parser(text, file_name).run();
}

}  // namespace engine::score
