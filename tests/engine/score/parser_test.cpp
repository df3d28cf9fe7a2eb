#include "engine/score/parser.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace engine::score {
namespace {

using ::testing::HasSubstr;

ParseResult run(std::string_view text, std::string_view file = "t.bmn") {
  ParseResult r = parse(text, file);
  // The contract holds for every input.
  EXPECT_NE(r.score.has_value(), !r.errors.empty());
  EXPECT_LE(r.errors.size(), kMaxErrors);
  for (const auto& e : r.errors) {
    EXPECT_GE(e.pos.line, 1u);
    EXPECT_GE(e.pos.column, 1u);
    EXPECT_FALSE(e.message.empty());
  }
  return r;
}

Score ok(std::string_view text, std::string_view file = "t.bmn") {
  ParseResult r = run(text, file);
  for (const auto& e : r.errors) ADD_FAILURE() << e.format();
  return r.score ? std::move(*r.score) : Score{};
}

// Exactly one error, at line:column, naming `token`, its message containing `fragment`.
Diagnostic one_error(std::string_view text, std::uint32_t line, std::uint32_t column,
                     std::string_view token, std::string_view fragment) {
  ParseResult r = run(text);
  EXPECT_EQ(r.errors.size(), 1u) << text;
  for (const auto& e : r.errors) std::cerr << "  " << e.format() << "\n";
  if (r.errors.empty()) return {};
  const Diagnostic& d = r.errors.front();
  EXPECT_EQ(d.pos, (SourcePos{line, column})) << d.format();
  EXPECT_EQ(d.token, token) << d.format();
  EXPECT_THAT(d.message, HasSubstr(std::string(fragment))) << d.format();
  EXPECT_EQ(d.file, "t.bmn");
  return d;
}

// A score whose line 4 is the pose statement `pose` (indented under `frame at 1`).
std::string pose(std::string_view statement, std::string_view header = "") {
  return "bmn 1\n" + std::string(header) + "bar 1\nframe at 1\n  " + std::string(statement) + "\n";
}

// The single statement of the single frame (a copy: the Score may be a temporary).
template <class T>
T only(const Score& s) {
  EXPECT_EQ(s.frames.size(), 1u);
  const T empty{};
  if (s.frames.empty() || s.frames[0].statements.size() != 1) {
    ADD_FAILURE() << "expected one statement";
    return empty;
  }
  const T* t = std::get_if<T>(&s.frames[0].statements[0]);
  if (!t) {
    ADD_FAILURE() << "wrong statement type";
    return empty;
  }
  return *t;
}

// --- the spec's example
// ---------------------------------------------------------------------------

constexpr std::string_view kSpecExample = R"(bmn 1
title "Port de bras, first exercise"
style cecchetti
tempo 66 bpm
meter 3/4

bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
  head square
frame at 3
  arms fifth-en-avant
  effort time -0.6 weight -0.4
bar 2
frame at 3
  right-hand 5.5 0.1 front       # the raised arm of the paper's Figure 6
  left-hand 5.5 0.1 front
  head turn left 0.4, tilt left 0.3
)";

TEST(Parser, SpecExampleParsesToTheExpectedTree) {
  const Score s = ok(kSpecExample, "scores/port.bmn");
  EXPECT_EQ(s.file, "scores/port.bmn");
  const Header& h = s.header;
  EXPECT_EQ(h.version, 1u);
  EXPECT_EQ(h.title, "Port de bras, first exercise");
  EXPECT_EQ(h.title_pos, (SourcePos{2, 1}));
  EXPECT_EQ(h.style, Style::cecchetti);
  EXPECT_EQ(h.style_pos, (SourcePos{3, 1}));
  ASSERT_TRUE(h.tempo.bpm);
  EXPECT_EQ(*h.tempo.bpm, 66.0);
  EXPECT_FALSE(h.tempo.word);
  EXPECT_EQ(h.meter.counts, 3u);
  EXPECT_EQ(h.meter.unit, 4u);
  EXPECT_FALSE(h.turnout);
  EXPECT_FALSE(h.rounded);
  ASSERT_EQ(h.dancers.size(), 1u);
  EXPECT_EQ(h.dancers[0].id, "A");

  ASSERT_EQ(s.bars.size(), 2u);
  EXPECT_EQ(s.bars[0].number, 1u);
  EXPECT_EQ(s.bars[0].pos, (SourcePos{7, 1}));
  EXPECT_EQ(s.bars[1].number, 2u);

  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_EQ(s.frames[0].bar, 1u);
  EXPECT_EQ(s.frames[0].count, 1.0);
  EXPECT_EQ(s.frames[0].dancer, "A");
  EXPECT_EQ(s.frames[0].pos, (SourcePos{8, 1}));
  EXPECT_EQ(s.frames[1].bar, 1u);
  EXPECT_EQ(s.frames[1].count, 3.0);
  EXPECT_EQ(s.frames[2].bar, 2u);
  EXPECT_EQ(s.frames[2].count, 3.0);

  // Frame 1: feet fifth right, arms fifth-en-bas, head square.
  const auto& f0 = s.frames[0].statements;
  ASSERT_EQ(f0.size(), 3u);
  const auto& feet = std::get<FeetSign>(f0[0]);
  EXPECT_EQ(feet.position, FeetPosition::fifth);
  EXPECT_EQ(feet.side, Side::right);
  EXPECT_EQ(feet.pos, (SourcePos{9, 3}));
  const auto& arms = std::get<ArmsSign>(f0[1]);
  EXPECT_EQ(arms.position, ArmPosition::fifth_en_bas);
  EXPECT_EQ(arms.name, "fifth-en-bas");
  EXPECT_FALSE(arms.side);
  const auto& head = std::get<CentreSign>(f0[2]);
  EXPECT_EQ(head.part, CentrePart::head);
  EXPECT_TRUE(head.square);
  EXPECT_TRUE(head.rotations.empty());

  // Frame 2: arms fifth-en-avant, effort.
  const auto& f1 = s.frames[1].statements;
  ASSERT_EQ(f1.size(), 2u);
  EXPECT_EQ(std::get<ArmsSign>(f1[0]).position, ArmPosition::fifth_en_avant);
  const auto& effort = std::get<EffortSign>(f1[1]);
  ASSERT_TRUE(effort.time && effort.weight);
  EXPECT_EQ(*effort.time, -0.6);
  EXPECT_EQ(*effort.weight, -0.4);
  EXPECT_FALSE(effort.space);

  // Frame 3: both hands 5.5 0.1 front, head turn left 0.4, tilt left 0.3.
  const auto& f2 = s.frames[2].statements;
  ASSERT_EQ(f2.size(), 3u);
  const auto& rh = std::get<ExtremitySign>(f2[0]);
  EXPECT_EQ(rh.which, Extremity::right_hand);
  EXPECT_EQ(rh.point.height, 5.5);
  EXPECT_EQ(rh.point.width, 0.1);
  EXPECT_EQ(rh.point.depth, Depth::front);
  EXPECT_EQ(rh.pos, (SourcePos{17, 3}));
  EXPECT_EQ(std::get<ExtremitySign>(f2[1]).which, Extremity::left_hand);
  const auto& turn = std::get<CentreSign>(f2[2]);
  EXPECT_FALSE(turn.square);
  ASSERT_EQ(turn.rotations.size(), 2u);
  EXPECT_EQ(turn.rotations[0].kind, RotationKind::turn);
  EXPECT_EQ(turn.rotations[0].dir, RotationDir::left);
  EXPECT_EQ(turn.rotations[0].amount, 0.4);
  EXPECT_EQ(turn.rotations[0].pos, (SourcePos{19, 8}));
  EXPECT_EQ(turn.rotations[1].kind, RotationKind::tilt);
  EXPECT_EQ(turn.rotations[1].dir, RotationDir::left);
  EXPECT_EQ(turn.rotations[1].amount, 0.3);
  EXPECT_EQ(turn.rotations[1].pos, (SourcePos{19, 23}));
}

TEST(Parser, SpecExampleWithCrlfTabsAndBom) {
  std::string text = "\xEF\xBB\xBF";
  for (char c : kSpecExample) {
    if (c == '\n')
      text += "\r\n";
    else
      text += c;
  }
  const Score s = ok(text);
  EXPECT_EQ(s.frames.size(), 3u);
  EXPECT_EQ(s.bars[1].pos, (SourcePos{15, 1}));
  const Score t = ok("bmn 1\nbar 1\nframe at 1\n\tarms second\n \t  plie demi\n");
  ASSERT_EQ(t.frames[0].statements.size(), 2u);
  EXPECT_EQ(std::get<PlieSign>(t.frames[0].statements[1]).pos, (SourcePos{5, 5}));
}

// --- defaults and the header
// ------------------------------------------------------------------------

TEST(Parser, Defaults) {
  const Score s = ok("bmn 1\nbar 1\nframe at 1\n", "scores/sub/port.de.bras.bmn");
  EXPECT_EQ(s.header.title, "port.de.bras");
  EXPECT_EQ(s.header.title_pos.line, 0u);
  EXPECT_EQ(s.header.style, Style::cecchetti);
  ASSERT_TRUE(s.header.tempo.word);
  EXPECT_EQ(*s.header.tempo.word, TempoWord::moderate);
  EXPECT_FALSE(s.header.tempo.bpm);
  EXPECT_EQ(s.header.meter.counts, 4u);
  EXPECT_EQ(s.header.meter.unit, 4u);
  ASSERT_EQ(s.header.dancers.size(), 1u);
  EXPECT_EQ(s.header.dancers[0].id, "A");
  EXPECT_EQ(s.header.dancers[0].name, "A");
  EXPECT_EQ(s.header.dancers[0].pos.line, 0u);
  EXPECT_TRUE(s.frames[0].statements.empty());
  EXPECT_EQ(ok("bmn 1\nbar 1\nframe at 1\n", "C:\\scores\\giselle.bmn").header.title, "giselle");
  EXPECT_EQ(ok("bmn 1\nbar 1\nframe at 1\n", "noext").header.title, "noext");
}

TEST(Parser, FullHeader) {
  const Score s = ok(R"(bmn 1
title "Le \"Cygne\" \\ noir"
style RAD
turnout 80.5
rounded 150
tempo allegro
meter 6/8
dancer O "Odette"
dancer S
bar 3
frame O at 6.75
frame S at 1
)");
  EXPECT_EQ(s.header.title, R"(Le "Cygne" \ noir)");
  EXPECT_EQ(s.header.style, Style::rad);
  EXPECT_EQ(s.header.turnout, 80.5);
  EXPECT_EQ(s.header.turnout_pos, (SourcePos{4, 1}));
  EXPECT_EQ(s.header.rounded, 150.0);
  EXPECT_EQ(s.header.rounded_pos, (SourcePos{5, 1}));
  EXPECT_EQ(s.header.tempo.word, TempoWord::allegro);
  EXPECT_EQ(s.header.tempo.pos, (SourcePos{6, 1}));
  EXPECT_EQ(s.header.meter.counts, 6u);
  EXPECT_EQ(s.header.meter.unit, 8u);
  ASSERT_EQ(s.header.dancers.size(), 2u);
  EXPECT_EQ(s.header.dancers[0].name, "Odette");
  EXPECT_EQ(s.header.dancers[1].name, "S");
  EXPECT_EQ(s.header.dancers[1].pos, (SourcePos{9, 1}));
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.frames[0].dancer, "O");
  EXPECT_EQ(s.frames[0].bar, 3u);
  EXPECT_EQ(s.frames[0].count, 6.75);
  EXPECT_EQ(s.frames[1].dancer, "S");
}

TEST(Parser, EveryTempoWord) {
  for (const char* w :
       {"slow", "moderate", "fast", "grave", "largo", "lento", "larghetto", "adagio", "andante",
        "andantino", "moderato", "allegretto", "allegro", "vivace", "presto", "prestissimo"}) {
    const Score s = ok("bmn 1\ntempo " + std::string(w) + "\nbar 1\nframe at 1\n");
    EXPECT_TRUE(s.header.tempo.word) << w;
  }
  EXPECT_EQ(ok("bmn 1\ntempo 20 bpm\nbar 1\nframe at 1\n").header.tempo.bpm, 20.0);
  EXPECT_EQ(ok("bmn 1\ntempo 300 BPM\nbar 1\nframe at 1\n").header.tempo.bpm, 300.0);
}

TEST(Parser, KeywordsAreCaseInsensitiveIdsAreNot) {
  const Score s =
      ok("BMN 1\nStyle Vaganova\nBar 1\nFRAME AT 1\n  RIGHT-HAND 4 1 LEVEL ON-HIP\n"
         "  Arms First\n");
  EXPECT_EQ(s.header.style, Style::vaganova);
  const auto& st = s.frames[0].statements;
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(std::get<ExtremitySign>(st[0]).hand_contact, HandContact::on_hip);
  EXPECT_EQ(std::get<ArmsSign>(st[1]).name, "first");  // lower-cased
  EXPECT_EQ(std::get<ArmsSign>(st[1]).position, ArmPosition::fifth_en_avant);

  const auto d = one_error("bmn 1\ndancer odette\ndancer S\nbar 1\nframe Odette at 1\n", 5, 7,
                           "Odette", "unknown dancer \"Odette\"");
  EXPECT_EQ(d.hint, "did you mean \"odette\"?");
}

TEST(Parser, DancerCalledAt) {
  const Score s = ok("bmn 1\ndancer at\ndancer b\nbar 1\nframe at at 1\nframe b at 1\n");
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.frames[0].dancer, "at");
  const Score t = ok("bmn 1\ndancer at\nbar 1\nframe at 2\n");
  EXPECT_EQ(t.frames[0].dancer, "at");
}

// --- timeline
// -------------------------------------------------------------------------------------

TEST(Parser, FramesPerDancerInTimeOrderAcrossBars) {
  const Score s = ok(R"(bmn 1
dancer A
dancer B
bar 1
frame A at 1
frame B at 1
frame A at 2.5
frame B at 1.33
bar 2
frame B at 1
frame A at 4.99
bar 7
frame A at 1
)");
  ASSERT_EQ(s.frames.size(), 7u);
  EXPECT_EQ(s.frames[3].count, 1.33);
  EXPECT_EQ(s.frames[6].bar, 7u);
  ASSERT_EQ(s.bars.size(), 3u);
  EXPECT_EQ(s.bars[2].number, 7u);
}

TEST(Parser, SingleDeclaredDancerNeedNotBeNamed) {
  const Score s = ok("bmn 1\ndancer Odile \"Odile\"\nbar 1\nframe at 1\nframe Odile at 2\n");
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.frames[0].dancer, "Odile");
  EXPECT_EQ(s.frames[1].dancer, "Odile");
  EXPECT_EQ(ok("bmn 1\nbar 1\nframe A at 1\n").frames[0].dancer, "A");
}

TEST(ParserErrors, BarNumbers) {
  one_error("bmn 1\nbar 0\nframe at 1\n", 2, 5, "0", "bar number 0 is out of range");
  one_error("bmn 1\nbar 1.5\nframe at 1\n", 2, 5, "1.5", "not a whole number");
  one_error("bmn 1\nbar 2\nframe at 1\nbar 2\n", 4, 5, "2", "bar 2 after bar 2");
  const auto d = one_error("bmn 1\nbar 5\nframe at 1\nbar 3\n", 4, 5, "3", "bar 3 after bar 5");
  EXPECT_THAT(d.hint, HasSubstr("line 2"));
  one_error("bmn 1\nbar\nframe at 1\n", 2, 4, "", "missing bar number");
  one_error("bmn 1\nbar 1 2\nframe at 1\n", 2, 7, "2", "unexpected \"2\" after the bar statement");
}

TEST(ParserErrors, FrameBeforeBar) {
  const auto d = one_error("bmn 1\nframe at 1\n  arms first\nbar 1\nframe at 1\n", 2, 1, "frame",
                           "\"frame\" before the first bar");
  EXPECT_EQ(d.hint, "add the line: bar 1");
}

TEST(ParserErrors, FrameCounts) {
  one_error("bmn 1\nbar 1\nframe at 5\n", 3, 10, "5", "count 5 is out of range");
  one_error("bmn 1\nmeter 3/4\nbar 1\nframe at 4\n", 4, 10, "4", "count 4 is out of range");
  EXPECT_TRUE(run("bmn 1\nmeter 3/4\nbar 1\nframe at 3.99\n").ok());
  one_error("bmn 1\nbar 1\nframe at 0.5\n", 3, 10, "0.5", "up to but not including 5");
  one_error("bmn 1\nbar 1\nframe at\n", 3, 9, "", "missing count");
  one_error("bmn 1\nbar 1\nframe 1\n", 3, 7, "1", "expected \"at\"");
  one_error("bmn 1\nbar 1\nframe A 1\n", 3, 9, "1", "expected \"at\"");
  one_error("bmn 1\nbar 1\nframe at 1 2\n", 3, 12, "2", "unexpected \"2\"");
}

TEST(ParserErrors, FramesOutOfOrder) {
  auto d = one_error("bmn 1\nbar 1\nframe at 2\nframe at 2\n", 4, 10, "2",
                     "frame of dancer \"A\" at bar 1 count 2 is not after its previous frame");
  EXPECT_THAT(d.expected, HasSubstr("line 3"));
  one_error("bmn 1\nbar 1\nframe at 3\nframe at 2.5\n", 4, 10, "2.5", "not after");
  // Another dancer's frames do not count.
  EXPECT_TRUE(run("bmn 1\ndancer A\ndancer B\nbar 1\nframe A at 3\nframe B at 1\n").ok());
}

TEST(ParserErrors, FrameDancers) {
  auto d = one_error("bmn 1\nbar 1\nframe B at 1\n", 3, 7, "B", "unknown dancer \"B\"");
  EXPECT_THAT(d.hint, HasSubstr("no dancer is declared"));
  d = one_error("bmn 1\ndancer A\ndancer B\nbar 1\nframe at 1\n", 5, 1, "frame",
                "does not name a dancer");
  EXPECT_EQ(d.expected, "one of A, B");
  d = one_error("bmn 1\ndancer Odette\ndancer Siegfried\nbar 1\nframe Odete at 1\n", 5, 7, "Odete",
                "unknown dancer");
  EXPECT_EQ(d.hint, "did you mean \"Odette\"?");
}

TEST(ParserErrors, IndentedFrameOrBar) {
  one_error("bmn 1\nbar 1\n  frame at 1\nframe at 2\n", 3, 3, "frame", "is indented");
  one_error("bmn 1\nbar 1\nframe at 1\n  bar 2\n", 4, 3, "bar", "is indented");
}

TEST(ParserErrors, TooManyFrames) {
  std::string text = "bmn 1\n";
  for (std::size_t f = 0; f <= kMaxFrames; ++f) {  // kMaxFrames + 1 frames
    if (f % 4 == 0) text += "bar " + std::to_string(f / 4 + 1) + "\n";
    text += "frame at " + std::to_string(f % 4 + 1) + "\n  arms second\n";
  }
  // Line of the last frame: 1 + per bar (1 + 4 * 2) lines; frame 10000 (0-based) opens bar 2501.
  const std::uint32_t line = 1 + 2500 * 9 + 1 + 1;
  const auto d = one_error(text, line, 1, "frame", "more than 10000 frames");
  EXPECT_EQ(d.pos.line, line);

  // Exactly kMaxFrames is fine.
  std::string fits = "bmn 1\n";
  for (std::size_t f = 0; f < kMaxFrames; ++f) {
    if (f % 4 == 0) fits += "bar " + std::to_string(f / 4 + 1) + "\n";
    fits += "frame at " + std::to_string(f % 4 + 1) + "\n";
  }
  EXPECT_EQ(ok(fits).frames.size(), kMaxFrames);
}

// --- header errors
// --------------------------------------------------------------------------------

TEST(ParserErrors, BmnFirst) {
  auto d = one_error("title \"x\"\nbmn 1\nbar 1\nframe at 1\n", 1, 1, "title",
                     "must start with \"bmn 1\"");
  EXPECT_EQ(d.hint, "add the line: bmn 1");
  one_error("# a comment\n\n  bar 1\n", 3, 3, "bar", "must start with \"bmn 1\"");
  one_error("bmn 2\nbar 1\nframe at 1\n", 1, 5, "2", "unsupported version \"2\"");
  one_error("bmn 1.5\nbar 1\nframe at 1\n", 1, 5, "1.5", "unsupported version");
  one_error("bmn\nbar 1\nframe at 1\n", 1, 4, "", "missing format version");
  one_error("bmn 1\nbmn 1\nbar 1\nframe at 1\n", 2, 1, "bmn", "\"bmn\" again");
}

TEST(ParserErrors, EmptyAndCommentOnly) {
  auto d = one_error("", 1, 1, "", "the score is empty");
  EXPECT_THAT(d.message, HasSubstr("bmn 1"));
  one_error("# nothing but\n   # comments\n\n", 1, 1, "", "the score is empty");
  one_error("\n\n\t\n", 1, 1, "", "the score is empty");
  one_error("bmn 1\n# no frames\nbar 1\n", 3, 1, "", "the score has no frames");
}

TEST(ParserErrors, HeaderStatementsOnceAndBeforeTheFirstBar) {
  auto d = one_error("bmn 1\nstyle rad\nstyle rad\nbar 1\nframe at 1\n", 3, 1, "style",
                     "second \"style\" statement");
  EXPECT_THAT(d.hint, HasSubstr("line 2"));
  one_error("bmn 1\nbar 1\nframe at 1\ntitle \"late\"\n", 4, 1, "title", "after the first bar");
  one_error("bmn 1\n  style rad\nbar 1\nframe at 1\n", 2, 3, "style", "is indented");
  d = one_error("bmn 1\ndancer A\ndancer A \"again\"\nbar 1\nframe at 1\n", 3, 8, "A",
                "dancer \"A\" declared twice");
  EXPECT_THAT(d.hint, HasSubstr("line 2"));
}

TEST(ParserErrors, HeaderValues) {
  one_error("bmn 1\nstyle balanchine\nbar 1\nframe at 1\n", 2, 7, "balanchine", "unknown style");
  auto d = one_error("bmn 1\nstyle vaganva\nbar 1\nframe at 1\n", 2, 7, "vaganva", "unknown style");
  EXPECT_EQ(d.hint, "did you mean \"vaganova\"?");
  one_error("bmn 1\nturnout 95\nbar 1\nframe at 1\n", 2, 9, "95", "turnout 95 is out of range");
  one_error("bmn 1\nturnout -1\nbar 1\nframe at 1\n", 2, 9, "-1", "out of range");
  one_error("bmn 1\nrounded 100\nbar 1\nframe at 1\n", 2, 9, "100", "out of range");
  one_error("bmn 1\ntempo 10 bpm\nbar 1\nframe at 1\n", 2, 7, "10", "tempo 10 is out of range");
  one_error("bmn 1\ntempo 66\nbar 1\nframe at 1\n", 2, 9, "", "missing unit");
  one_error("bmn 1\ntempo 66 bps\nbar 1\nframe at 1\n", 2, 10, "bps", "unknown unit");
  d = one_error("bmn 1\ntempo fats\nbar 1\nframe at 1\n", 2, 7, "fats", "unknown tempo \"fats\"");
  EXPECT_EQ(d.hint, "did you mean \"fast\"?");
  one_error("bmn 1\ntempo\nbar 1\nframe at 1\n", 2, 6, "", "missing tempo");
  one_error("bmn 1\nmeter 17/4\nbar 1\nframe at 1\n", 2, 7, "17", "out of range");
  one_error("bmn 1\nmeter 0/4\nbar 1\nframe at 1\n", 2, 7, "0", "out of range");
  one_error("bmn 1\nmeter 3/5\nbar 1\nframe at 1\n", 2, 9, "5", "not a note value");
  one_error("bmn 1\nmeter 3/32\nbar 1\nframe at 1\n", 2, 9, "32", "out of range");
  one_error("bmn 1\nmeter 3\nbar 1\nframe at 1\n", 2, 8, "", "missing \"/\"");
  one_error("bmn 1\nmeter 3 4\nbar 1\nframe at 1\n", 2, 9, "4", "expected \"/\"");
  one_error("bmn 1\nmeter 2.5/4\nbar 1\nframe at 1\n", 2, 7, "2.5", "not a whole number");
  one_error("bmn 1\ntitle Giselle\nbar 1\nframe at 1\n", 2, 7, "Giselle", "title must be a string");
  one_error("bmn 1\ntitle\nbar 1\nframe at 1\n", 2, 6, "", "missing title");
  one_error("bmn 1\ntitle \"a\" \"b\"\nbar 1\nframe at 1\n", 2, 11, "\"b\"", "unexpected");
  one_error("bmn 1\ndancer 1\nbar 1\nframe at 1\n", 2, 8, "1", "invalid dancer id");
  one_error("bmn 1\ndancer\nbar 1\nframe at 1\n", 2, 7, "", "missing dancer id");
  one_error("bmn 1\ndancer A B\nbar 1\nframe at 1\n", 2, 10, "B", "unexpected");
}

TEST(ParserErrors, TooManyDancers) {
  std::string text = "bmn 1\n";
  for (int i = 0; i <= 100; ++i) text += "dancer D" + std::to_string(i) + "\n";
  text += "bar 1\nframe D0 at 1\n";
  one_error(text, 102, 8, "D100", "too many dancers");
}

TEST(ParserErrors, UnknownStatement) {
  auto d = one_error("bmn 1\nbra 1\nframe at 1\n", 2, 1, "bra", "unknown statement \"bra\"");
  EXPECT_EQ(d.hint, "did you mean \"bar\"?");
  d = one_error(pose("rigth-hand 4 1 level"), 4, 3, "rigth-hand", "unknown statement");
  EXPECT_EQ(d.hint, "did you mean \"right-hand\"?");
  EXPECT_THAT(d.expected, HasSubstr("a pose statement"));
  one_error(pose("5 4 1 level"), 4, 3, "5", "expected a statement");
  one_error(pose("\"str\""), 4, 3, "\"str\"", "expected a statement");
}

// --- pose statements
// ------------------------------------------------------------------------------

TEST(ParserErrors, PoseOutsideAFrame) {
  auto d = one_error("bmn 1\nbar 1\nframe at 1\nright-hand 4 1 level\n", 4, 1, "right-hand",
                     "\"right-hand\" outside a frame");
  EXPECT_THAT(d.hint, HasSubstr("indent it"));
  one_error("bmn 1\n  arms first\nbar 1\nframe at 1\n", 2, 3, "arms", "outside a frame");
  one_error("bmn 1\nbar 1\n  arms first\nframe at 1\n", 3, 3, "arms", "outside a frame");
  // An unindented line ends the frame.
  one_error("bmn 1\nbar 1\nframe at 1\nbar 2\n  arms first\nframe at 1\n", 5, 3, "arms",
            "outside a frame");
}

TEST(Parser, Extremities) {
  const Score s = ok(pose("right-foot 1 -0.5 behind support demi-pointe"));
  const auto& e = only<ExtremitySign>(s);
  EXPECT_EQ(e.which, Extremity::right_foot);
  EXPECT_EQ(e.point.height, 1.0);
  EXPECT_EQ(e.point.width, -0.5);
  EXPECT_EQ(e.point.depth, Depth::behind);
  EXPECT_TRUE(e.support);
  EXPECT_EQ(e.foot_contact, FootContact::demi_pointe);
  EXPECT_EQ(e.hand_contact, HandContact::none);
  EXPECT_EQ(e.pos, (SourcePos{4, 3}));

  const auto& t = only<ExtremitySign>(ok(pose("left-foot 1.5 0.5 front touch")));
  EXPECT_FALSE(t.support);
  EXPECT_EQ(t.foot_contact, FootContact::touch);
  const auto& p = only<ExtremitySign>(ok(pose("left-foot 1 0 level pointe support")));
  EXPECT_TRUE(p.support);
  EXPECT_EQ(p.foot_contact, FootContact::pointe);
  const auto& h = only<ExtremitySign>(ok(pose("left-hand 6 1 level on-shoulder")));
  EXPECT_EQ(h.hand_contact, HandContact::on_shoulder);
  const auto& bare = only<ExtremitySign>(ok(pose("right-hand 4 1 level")));
  EXPECT_FALSE(bare.support);
  EXPECT_EQ(bare.foot_contact, FootContact::none);
}

TEST(ParserErrors, ExtremityValues) {
  one_error(pose("right-hand 7 1 level"), 4, 14, "7", "height 7 is out of range");
  one_error(pose("right-hand 0.5 1 level"), 4, 14, "0.5", "height 0.5 is out of range");
  one_error(pose("right-hand 4 1.5 level"), 4, 16, "1.5", "width 1.5 is out of range");
  one_error(pose("right-hand 4 -1.01 level"), 4, 16, "-1.01", "width -1.01 is out of range");
  auto d = one_error(pose("right-hand 4 1 levle"), 4, 18, "levle", "unknown depth \"levle\"");
  EXPECT_EQ(d.hint, "did you mean \"level\"?");
  EXPECT_EQ(d.expected, "one of front, level, behind");
  one_error(pose("right-hand 4 1"), 4, 17, "", "missing depth");
  one_error(pose("right-hand 4"), 4, 15, "", "missing width");
  one_error(pose("right-hand"), 4, 13, "", "missing height");
  one_error(pose("right-hand four 1 level"), 4, 14, "four", "expected height, found \"four\"");
}

TEST(ParserErrors, Contacts) {
  auto d = one_error(pose("right-foot 1 0 level support demi-point"), 4, 32, "demi-point",
                     "unknown foot contact \"demi-point\"");
  EXPECT_EQ(d.message,
            "unknown foot contact \"demi-point\"; expected one of support, flat, demi-pointe, "
            "pointe, touch; did you mean \"demi-pointe\"?");
  EXPECT_EQ(
      d.format(),
      "t.bmn:4:32: error: unknown foot contact \"demi-point\"; expected one of support, flat, "
      "demi-pointe, pointe, touch; did you mean \"demi-pointe\"?");
  d = one_error(pose("right-foot 1 0 level support touch"), 4, 32, "touch",
                "\"touch\" with \"support\"");
  EXPECT_THAT(d.hint, HasSubstr("tendu"));
  one_error(pose("right-foot 1 0 level touch support"), 4, 30, "support",
            "\"support\" with \"touch\"");
  one_error(pose("right-foot 1 0 level flat pointe"), 4, 29, "pointe", "second contact \"pointe\"");
  one_error(pose("right-foot 1 0 level support support"), 4, 32, "support", "given twice");
  d = one_error(pose("right-hand 4 1 level pointe"), 4, 24, "pointe",
                "foot contact \"pointe\" on \"right-hand\"");
  EXPECT_EQ(d.expected, "one of on-hip, on-shoulder");
  EXPECT_THAT(d.hint, HasSubstr("right-foot and left-foot"));
  d = one_error(pose("left-foot 1 0 level on-hip"), 4, 23, "on-hip",
                "hand contact \"on-hip\" on \"left-foot\"");
  EXPECT_THAT(d.hint, HasSubstr("right-hand and left-hand"));
  one_error(pose("left-hand 4 1 level on-hip on-shoulder"), 4, 30, "on-shoulder", "second contact");
  d = one_error(pose("left-hand 4 1 level on-hp"), 4, 23, "on-hp", "unknown hand contact");
  EXPECT_EQ(d.hint, "did you mean \"on-hip\"?");
  one_error(pose("left-hand 4 1 level 5"), 4, 23, "5", "expected a contact");
}

TEST(Parser, Bends) {
  const auto& b = only<BendSign>(ok(pose("right-elbow 3.5 0.8 front")));
  EXPECT_EQ(b.which, BendJoint::right_elbow);
  EXPECT_EQ(b.point.height, 3.5);
  EXPECT_EQ(b.point.width, 0.8);
  EXPECT_EQ(b.point.depth, Depth::front);
  EXPECT_EQ(only<BendSign>(ok(pose("left-knee 2 0.3 level"))).which, BendJoint::left_knee);
  one_error(pose("right-knee 2 0.5 forward"), 4, 20, "forward", "unknown depth");
  one_error(pose("left-elbow 3 0.5 front support"), 4, 26, "support", "unexpected \"support\"");
}

TEST(Parser, CentreRotations) {
  const auto& c = only<CentreSign>(ok(pose("body bend back, tilt right 1, turn left 0")));
  EXPECT_EQ(c.part, CentrePart::body);
  ASSERT_EQ(c.rotations.size(), 3u);
  EXPECT_EQ(c.rotations[0].kind, RotationKind::bend);
  EXPECT_EQ(c.rotations[0].dir, RotationDir::back);
  EXPECT_FALSE(c.rotations[0].amount);  // the preset's default
  EXPECT_EQ(c.rotations[1].dir, RotationDir::right);
  EXPECT_EQ(c.rotations[1].amount, 1.0);
  EXPECT_EQ(c.rotations[2].amount, 0.0);
  const auto& p = only<CentreSign>(ok(pose("pelvis bend forward 0.2")));
  EXPECT_EQ(p.part, CentrePart::pelvis);
  EXPECT_EQ(p.rotations[0].dir, RotationDir::forward);
  const auto& sq = only<CentreSign>(ok(pose("body square")));
  EXPECT_TRUE(sq.square);
  EXPECT_TRUE(sq.rotations.empty());
}

TEST(Parser, BareSquareIsThreeCentreSigns) {
  const Score s = ok(pose("square"));
  const auto& st = s.frames[0].statements;
  ASSERT_EQ(st.size(), 3u);
  const CentrePart parts[] = {CentrePart::head, CentrePart::body, CentrePart::pelvis};
  for (int i = 0; i < 3; ++i) {
    const auto& c = std::get<CentreSign>(st[i]);
    EXPECT_EQ(c.part, parts[i]);
    EXPECT_TRUE(c.square);
    EXPECT_EQ(c.pos, (SourcePos{4, 3}));
  }
}

TEST(ParserErrors, CentreRotations) {
  one_error(pose("head tilt left 2"), 4, 18, "2", "rotation amount 2 is out of range");
  one_error(pose("head tilt left -0.1"), 4, 18, "-0.1", "out of range");
  auto d = one_error(pose("head tilt up"), 4, 13, "up", "unknown tilt direction \"up\"");
  EXPECT_EQ(d.expected, "one of left, right");
  d = one_error(pose("head bend left"), 4, 13, "left", "unknown bend direction \"left\"");
  EXPECT_EQ(d.expected, "one of forward, back");
  one_error(pose("head turn forward"), 4, 13, "forward", "unknown turn direction");
  d = one_error(pose("head tilt left, tilt right"), 4, 19, "tilt", "second \"tilt\" in one head");
  one_error(pose("head square, tilt left"), 4, 14, ",", "after \"head square\"");
  one_error(pose("head"), 4, 7, "", "missing rotation");
  d = one_error(pose("head twist left"), 4, 8, "twist", "unknown rotation \"twist\"");
  EXPECT_EQ(d.expected, "one of tilt, turn, bend, square");
  one_error(pose("head turn left 0.4 tilt left"), 4, 22, "tilt", "unexpected \"tilt\"");
  one_error(pose("head turn left,"), 4, 18, "", "missing rotation");
  one_error(pose("body tilt left, square"), 4, 19, "square", "unknown rotation");
  one_error(pose("square head"), 4, 10, "head", "unexpected");
}

TEST(Parser, ArmsResolvedPerStyle) {
  struct Case {
    const char* style;
    const char* statement;
    ArmPosition position;
    std::optional<Side> side;
  };
  const Case cases[] = {
      {"cecchetti", "arms first", ArmPosition::first, std::nullopt},
      {"cecchetti", "arms third", ArmPosition::third, Side::right},
      {"cecchetti", "arms third left", ArmPosition::third, Side::left},
      {"cecchetti", "arms fourth-en-avant left", ArmPosition::fourth_en_avant, Side::left},
      {"cecchetti", "arms demi-seconde", ArmPosition::demi_seconde, std::nullopt},
      {"vaganova", "arms first", ArmPosition::fifth_en_avant, std::nullopt},
      {"vaganova", "arms preparatory", ArmPosition::fifth_en_bas, std::nullopt},
      {"vaganova", "arms third", ArmPosition::fifth_en_haut, std::nullopt},
      {"vaganova", "arms fourth-en-haut right", ArmPosition::fourth_en_haut, Side::right},
      {"rad", "arms bras-bas", ArmPosition::fifth_en_bas, std::nullopt},
      {"rad", "arms first", ArmPosition::fifth_en_avant, std::nullopt},
      {"rad", "arms demi-bras", ArmPosition::demi_seconde, std::nullopt},
      {"rad", "arms third left", ArmPosition::fourth_en_avant, Side::left},
      {"rad", "arms fourth", ArmPosition::fourth_en_haut, Side::right},
      {"rad", "arms fifth", ArmPosition::fifth_en_haut, std::nullopt},
      {"rad", "arms second-arabesque left", ArmPosition::second_arabesque, Side::left},
      {"cecchetti", "arms third-arabesque right", ArmPosition::third_arabesque, Side::right},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.style) + ": " + c.statement);
    const auto& a = only<ArmsSign>(ok(pose(c.statement, "style " + std::string(c.style) + "\n")));
    EXPECT_EQ(a.position, c.position);
    EXPECT_EQ(a.side, c.side);
    EXPECT_EQ(a.name,
              std::string(c.statement).substr(5, std::string(c.statement).find(' ', 5) - 5));
  }
}

TEST(ParserErrors, CrossStyleArmName) {
  auto d = one_error(pose("arms preparatory"), 4, 8, "preparatory",
                     "\"preparatory\" is a Vaganova name");
  EXPECT_EQ(d.hint, "in cecchetti say fifth-en-bas");
  d = one_error(pose("arms bras-bas", "style vaganova\n"), 5, 8, "bras-bas",
                "\"bras-bas\" is an RAD name");
  EXPECT_EQ(d.hint, "in vaganova say preparatory");
  d = one_error(pose("arms fourth"), 5 - 1, 8, "fourth", "is an RAD name");
  EXPECT_EQ(d.hint, "in cecchetti say fourth-en-haut");
  d = one_error(pose("arms preparatory", "style rad\n"), 5, 8, "preparatory", "Vaganova name");
  EXPECT_EQ(d.hint, "in rad say bras-bas");
}

TEST(ParserErrors, ArmSides) {
  auto d = one_error(pose("arms second right"), 4, 15, "right",
                     "side \"right\" on the symmetric position \"second\"");
  one_error(pose("arms third right", "style vaganova\n"), 5, 14, "right", "symmetric position");
  one_error(pose("arms bras-bas left", "style rad\n"), 5, 17, "left", "symmetric");
  d = one_error(pose("arms first-arabesque"), 4, 23, "", "missing side for \"first-arabesque\"");
  EXPECT_THAT(d.expected, HasSubstr("forward arm"));
  d = one_error(pose("arms third rigth"), 4, 14, "rigth", "unknown side");
  EXPECT_EQ(d.hint, "did you mean \"right\"?");
  one_error(pose("arms third right left"), 4, 20, "left", "unexpected");
  one_error(pose("arms second 5"), 4, 15, "5", "unexpected");
  d = one_error(pose("arms fith-en-haut"), 4, 8, "fith-en-haut", "unknown arm position");
  EXPECT_EQ(d.hint, "did you mean \"fifth-en-haut\"?");
  one_error(pose("arms"), 4, 7, "", "missing arm position");
}

TEST(Parser, FeetPlieReleveElevation) {
  auto f = only<FeetSign>(ok(pose("feet fifth left")));
  EXPECT_EQ(f.position, FeetPosition::fifth);
  EXPECT_EQ(f.side, Side::left);
  f = only<FeetSign>(ok(pose("feet fourth")));
  EXPECT_EQ(f.side, Side::right);
  f = only<FeetSign>(ok(pose("feet second")));
  EXPECT_EQ(f.position, FeetPosition::second);
  EXPECT_FALSE(f.side);
  EXPECT_EQ(only<PlieSign>(ok(pose("plie grand"))).depth, PlieDepth::grand);
  EXPECT_EQ(only<ReleveSign>(ok(pose("releve demi"))).height, ReleveHeight::demi);
  EXPECT_EQ(only<ElevationSign>(ok(pose("elevation 200"))).cm, 200.0);
  EXPECT_EQ(only<ElevationSign>(ok(pose("elevation 0.5"))).cm, 0.5);
}

TEST(ParserErrors, FeetPlieReleveElevation) {
  auto d = one_error(pose("feet first right"), 4, 14, "right", "side \"right\" on feet first");
  EXPECT_THAT(d.hint, HasSubstr("symmetric"));
  one_error(pose("feet sixth"), 4, 8, "sixth", "unknown feet position");
  one_error(pose("feet fifth up"), 4, 14, "up", "unknown front foot");
  one_error(pose("plie deep"), 4, 8, "deep", "unknown plie depth");
  auto r = one_error(pose("releve ful"), 4, 10, "ful", "unknown releve height");
  EXPECT_EQ(r.hint, "did you mean \"full\"?");
  one_error(pose("elevation 0"), 4, 13, "0", "elevation 0 is out of range");
  one_error(pose("elevation 250"), 4, 13, "250", "out of range");
  one_error(pose("plie demi extra"), 4, 13, "extra", "unexpected \"extra\" after the plie");
}

TEST(Parser, MovementStatements) {
  const Score s = ok(pose("path left-hand via 4 1 front") +
                     "  turn 2 left\n  facing back-right\n  location -1.5 50\n"
                     "  effort space 1\n");
  const auto& st = s.frames[0].statements;
  ASSERT_EQ(st.size(), 5u);
  const auto& path = std::get<PathSign>(st[0]);
  EXPECT_EQ(path.which, Extremity::left_hand);
  EXPECT_EQ(path.via.height, 4.0);
  EXPECT_EQ(path.via.depth, Depth::front);
  EXPECT_EQ(std::get<TurnSign>(st[1]).turns, 2u);
  EXPECT_EQ(std::get<TurnSign>(st[1]).dir, Side::left);
  EXPECT_EQ(std::get<FacingSign>(st[2]).facing, Facing::back_right);
  EXPECT_EQ(std::get<LocationSign>(st[3]).x, -1.5);
  EXPECT_EQ(std::get<LocationSign>(st[3]).z, 50.0);
  const auto& e = std::get<EffortSign>(st[4]);
  EXPECT_FALSE(e.weight);
  EXPECT_FALSE(e.time);
  EXPECT_EQ(e.space, 1.0);
  EXPECT_EQ(e.pos, (SourcePos{8, 3}));
}

TEST(ParserErrors, MovementStatements) {
  one_error(pose("path left-hand 4 1 front"), 4, 18, "4", "expected \"via\"");
  one_error(pose("path left-elbow via 4 1 front"), 4, 8, "left-elbow", "unknown extremity");
  one_error(pose("path left-hand via 7 1 front"), 4, 22, "7", "height 7 is out of range");
  one_error(pose("turn 9 right"), 4, 8, "9", "number of turns 9 is out of range");
  one_error(pose("turn 0 right"), 4, 8, "0", "out of range");
  one_error(pose("turn 1.5 right"), 4, 8, "1.5", "not a whole number");
  one_error(pose("turn 2 up"), 4, 10, "up", "unknown turn direction");
  one_error(pose("turn right"), 4, 8, "right", "expected number of turns");
  auto d = one_error(pose("facing fornt"), 4, 10, "fornt", "unknown facing direction");
  EXPECT_EQ(d.hint, "did you mean \"front\"?");
  one_error(pose("location 60 0"), 4, 12, "60", "location x 60 is out of range");
  one_error(pose("location 0 -50.5"), 4, 14, "-50.5", "location z -50.5 is out of range");
  one_error(pose("location 0"), 4, 13, "", "missing location z");
  one_error(pose("effort"), 4, 9, "", "missing effort factor");
  one_error(pose("effort weight 2"), 4, 17, "2", "weight 2 is out of range");
  one_error(pose("effort time -0.5 time 1"), 4, 20, "time", "\"time\" given twice");
  d = one_error(pose("effort wieght 1"), 4, 10, "wieght", "unknown effort factor");
  EXPECT_EQ(d.hint, "did you mean \"weight\"?");
  one_error(pose("effort weight"), 4, 16, "", "missing weight");
}

// --- lexical and number errors through the parser
// ---------------------------------------------------

TEST(ParserErrors, Numbers) {
  auto d = one_error(pose("elevation 1e309"), 4, 13, "1e309", "invalid number \"1e309\"");
  EXPECT_EQ(d.hint, "exponents are not allowed; write the decimal value");
  d = one_error(pose("right-hand NaN 1 level"), 4, 14, "NaN", "\"NaN\" is not a number");
  EXPECT_THAT(d.hint, HasSubstr("nan and inf"));
  one_error(pose("right-hand 4 inf level"), 4, 16, "inf", "is not a number");
  one_error(pose("head tilt left nan"), 4, 18, "nan", "is not a number");
  one_error("bmn 1\ntempo NaN bpm\nbar 1\nframe at 1\n", 2, 7, "NaN", "is not a number");
  d = one_error(pose("turn 0x2 right"), 4, 8, "0x2", "invalid number");
  EXPECT_THAT(d.hint, HasSubstr("hexadecimal"));
  d = one_error(pose("elevation 5."), 4, 13, "5.", "invalid number");
  EXPECT_THAT(d.hint, HasSubstr("decimal point"));
  one_error(pose("elevation 1.2.3"), 4, 13, "1.2.3", "invalid number");
  one_error(pose("elevation " + std::string(40, '1')), 4, 13, std::string(40, '1'), "too long");
  one_error(pose("elevation 99999999999999999999"), 4, 13, "99999999999999999999", "out of range");
  // .5 and +1 are numbers.
  EXPECT_EQ(only<ExtremitySign>(ok(pose("left-hand 4 .5 level"))).point.width, 0.5);
  EXPECT_EQ(only<ExtremitySign>(ok(pose("left-hand +4 -.5 level"))).point.width, -0.5);
}

TEST(ParserErrors, Encoding) {
  auto d = one_error("bmn 1\ntitle \"caf\xC3\xA9 \xFF\"\nbar 1\nframe at 1\n", 2, 13, "0xFF",
                     "invalid UTF-8 byte 0xFF");
  one_error(std::string("bmn 1\nbar 1\0\nframe at 1\n", 21), 2, 6, "0x00", "NUL");
  one_error("bmn 1\nbar 1\nframe at 1\n  arms first\x01\n", 4, 13, "0x01", "control character");
  one_error("bmn 1\rbar 1\rframe at 1\r", 1, 6, "0x0D", "carriage return");
  // Columns after multi-byte characters count code points.
  one_error("bmn 1\ntitle \"\xE2\x99\xAB\xE2\x99\xAB\" x\nbar 1\nframe at 1\n", 2, 12, "x",
            "unexpected \"x\"");
  one_error(pose("arms first # \xC3"), 4, 16, "0xC3", "invalid UTF-8");
  one_error("bmn 1\ntitle \"open\nbar 1\nframe at 1\n", 2, 7, "\"", "unterminated string");
  one_error("bmn 1\ntitle \"a\\tb\"\nbar 1\nframe at 1\n", 2, 9, "\\t", "unknown escape");
  one_error(pose("arms first; feet first"), 4, 13, ";", "unexpected character \";\"");
}

TEST(ParserErrors, LongLineIsOneErrorAndSkipped) {
  const std::string line(kMaxLineLength + 1, 'x');
  ParseResult r = run("bmn 1\n" + line + "\nbar 1\nframe at 1\n  plie deep\n");
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0].pos, (SourcePos{2, 1}));
  EXPECT_THAT(r.errors[0].message, HasSubstr("line is 4097 bytes long"));
  EXPECT_EQ(r.errors[1].pos, (SourcePos{5, 8}));  // parsing went on

  // Exactly kMaxLineLength bytes is allowed (here: a comment).
  EXPECT_TRUE(
      run("bmn 1\n#" + std::string(kMaxLineLength - 1, 'x') + "\nbar 1\nframe at 1\n").ok());

  // A megabyte on one line, binary junk included.
  std::string mega(1 << 20, 'a');
  mega[100] = '\0';
  mega[200] = '\xFF';
  r = run("bmn 1\nbar 1\nframe at 1\n" + mega + "\n");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].pos, (SourcePos{4, 1}));
  EXPECT_THAT(r.errors[0].message, HasSubstr("1048576 bytes"));
}

TEST(ParserErrors, TextOverTheLimitIsOneError) {
  std::string text = "bmn 1\nbar 1\nframe at 1\n";
  while (text.size() <= kMaxBytes) text += "  arms bogus\n";  // would be many errors
  ParseResult r = run(text);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].pos, (SourcePos{1, 1}));
  EXPECT_THAT(r.errors[0].message, HasSubstr("more than the limit"));
  EXPECT_THAT(r.errors[0].expected, HasSubstr("4194304"));
}

// --- several errors
// -------------------------------------------------------------------------------

TEST(ParserErrors, AllErrorsWithPositionsAndParsingGoesOn) {
  const ParseResult r = run(R"(bmn 1
style vaganova
tempo fats
bar 1
frame at 1
  right-foot 1 0 level support demi-point
  arms preparatory
  arms fourth
  head tilt left 2, tilt right
frame at 5
  plie demi
right-hand 4 1 level
bar 1
frame at 2
  facing fornt
)");
  struct Want {
    std::uint32_t line, column;
    const char* token;
  };
  const Want want[] = {{3, 7, "fats"}, {6, 32, "demi-point"}, {8, 8, "fourth"}, {9, 18, "2"},
                       {10, 10, "5"},  {12, 1, "right-hand"}, {13, 5, "1"},     {15, 10, "fornt"}};
  ASSERT_EQ(r.errors.size(), std::size(want));
  for (std::size_t i = 0; i < std::size(want); ++i) {
    EXPECT_EQ(r.errors[i].pos, (SourcePos{want[i].line, want[i].column})) << r.errors[i].format();
    EXPECT_EQ(r.errors[i].token, want[i].token) << r.errors[i].format();
  }
}

TEST(ParserErrors, ErrorsAreCappedAtKMaxErrors) {
  std::string text = "bmn 1\nbar 1\nframe at 1\n";
  for (int i = 0; i < 150; ++i) text += "  plie deep\n";  // lines 4..153
  ParseResult r = run(text);
  ASSERT_EQ(r.errors.size(), kMaxErrors);
  for (std::size_t i = 0; i + 1 < kMaxErrors; ++i) {
    EXPECT_EQ(r.errors[i].pos, (SourcePos{static_cast<std::uint32_t>(4 + i), 8}));
    EXPECT_THAT(r.errors[i].message, HasSubstr("unknown plie depth"));
  }
  EXPECT_THAT(r.errors.back().message, HasSubstr("too many errors"));
  EXPECT_THAT(r.errors.back().message, HasSubstr("suppressed"));
  EXPECT_EQ(r.errors.back().pos.line, 4u + kMaxErrors - 1);

  // Exactly kMaxErrors errors are all reported.
  text = "bmn 1\nbar 1\nframe at 1\n";
  for (std::size_t i = 0; i < kMaxErrors; ++i) text += "  plie deep\n";
  r = run(text);
  ASSERT_EQ(r.errors.size(), kMaxErrors);
  EXPECT_THAT(r.errors.back().message, HasSubstr("unknown plie depth"));
}

// --- hostile input
// --------------------------------------------------------------------------------

TEST(ParserHostile, RandomBytesNeverCrash) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 400);
  for (int i = 0; i < 2000; ++i) {
    std::string s(static_cast<std::size_t>(len(rng)), '\0');
    for (char& c : s) c = static_cast<char>(byte(rng));
    const ParseResult r = run(s);
    EXPECT_FALSE(r.ok());
  }
}

TEST(ParserHostile, MutatedScoresNeverCrash) {
  // Random edits of a valid score: every result keeps the contract (checked in run()).
  const std::string alphabet = " \t\n\r#\",/.-+0123456789eEabtfxAZ\x80\xC3\xFF";
  std::mt19937 rng(777);
  int parsed = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string s(kSpecExample);
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0:
          s[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          s.erase(at, 1 + rng() % 3);
          break;
        default:
          s.insert(at, 1, alphabet[rng() % alphabet.size()]);
          break;
      }
      if (s.empty()) s = "x";
    }
    parsed += run(s).ok();
  }
  EXPECT_GT(parsed, 0);  // some edits (in comments, numbers) keep the score valid
}

TEST(ParserHostile, NulOnly) {
  const ParseResult r = run(std::string(1000, '\0'));
  ASSERT_EQ(r.errors.size(), 1u);  // the NUL line (no "empty score" on top of it)
  EXPECT_EQ(r.errors[0].token, "0x00");
  EXPECT_EQ(r.errors[0].pos, (SourcePos{1, 1}));
}

TEST(ParserHostile, ManyLinesOfJunkStopAtTheCap) {
  std::string junk;
  for (int i = 0; i < 100000; ++i) junk += "@@\n";
  const ParseResult r = run(junk);
  EXPECT_EQ(r.errors.size(), kMaxErrors);
}

}  // namespace
}  // namespace engine::score
