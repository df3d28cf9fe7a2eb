#include "engine/exports/bvh_import.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>

#include <glm/gtc/constants.hpp>

namespace engine::exports {
namespace {

constexpr std::size_t kMaxJoints = 1024;
constexpr std::size_t kMaxValues = 10'000'000;

struct Token {
  std::string_view text;
  std::size_t line;
};

class Reader {
 public:
  explicit Reader(std::string_view t) : text_(t) {}

  BvhReadResult run() {
    BvhReadResult r;
    BvhFile f;
    if (!hierarchy(f) || !motion(f)) {
      r.error = error_;
      return r;
    }
    r.file = std::move(f);
    return r;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0, line_ = 1;
  std::string error_;
  std::optional<Token> peeked_;

  std::optional<Token> next() {
    if (peeked_) {
      auto t = peeked_;
      peeked_.reset();
      return t;
    }
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') ++line_;
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
        ++pos_;
        continue;
      }
      break;
    }
    if (pos_ >= text_.size()) return std::nullopt;
    const std::size_t b = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') break;
      ++pos_;
    }
    return Token{text_.substr(b, pos_ - b), line_};
  }
  std::optional<Token> peek() {
    if (!peeked_) peeked_ = next();
    return peeked_;
  }
  // The rest of the current line (for joint names with spaces), trimmed; stops before '{'.
  std::string rest_of_line() {
    std::string out;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '{') out += text_[pos_++];
    const auto b = out.find_first_not_of(" \t\r");
    const auto e = out.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : out.substr(b, e - b + 1);
  }

  bool fail(std::size_t line, const std::string& msg) {
    if (error_.empty()) error_ = "line " + std::to_string(line) + ": " + msg;
    return false;
  }
  static bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      char x = a[i], y = b[i];
      if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
      if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
      if (x != y) return false;
    }
    return true;
  }
  bool expect(std::string_view word) {
    auto t = next();
    if (!t) return fail(line_, "unexpected end of file; expected \"" + std::string(word) + "\"");
    if (!iequals(t->text, word))
      return fail(t->line,
                  "expected \"" + std::string(word) + "\", found \"" + std::string(t->text) + "\"");
    return true;
  }
  bool number(double& v, const char* what) {
    auto t = next();
    if (!t) return fail(line_, std::string("unexpected end of file; expected ") + what);
    std::string_view s = t->text;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
      return fail(t->line,
                  std::string("expected ") + what + ", found \"" + std::string(t->text) + "\"");
    return true;
  }
  bool vec3(glm::dvec3& v) {
    return number(v.x, "a number") && number(v.y, "a number") && number(v.z, "a number");
  }

  bool hierarchy(BvhFile& f) {
    if (!expect("HIERARCHY")) return false;
    bool any_root = false;
    for (;;) {
      auto t = peek();
      if (!t) return fail(line_, "unexpected end of file; expected ROOT or MOTION");
      if (iequals(t->text, "MOTION")) break;
      if (!iequals(t->text, "ROOT"))
        return fail(t->line, "expected ROOT or MOTION, found \"" + std::string(t->text) + "\"");
      next();
      if (!joint(f, -1, t->line, 0)) return false;
      any_root = true;
    }
    if (!any_root) return fail(line_, "the hierarchy has no ROOT");
    return true;
  }

  // After "ROOT" / "JOINT": name { OFFSET CHANNELS children }.
  bool joint(BvhFile& f, int parent, std::size_t line, int depth) {
    if (f.joints.size() >= kMaxJoints)
      return fail(line, "more than " + std::to_string(kMaxJoints) + " joints");
    if (depth > 256) return fail(line, "the hierarchy is nested too deeply");
    BvhJoint j;
    j.name = rest_of_line();
    if (j.name.empty()) return fail(line, "a joint needs a name");
    j.parent = parent;
    if (!expect("{") || !expect("OFFSET") || !vec3(j.offset)) return false;
    auto ct = peek();
    if (ct && iequals(ct->text, "CHANNELS")) {
      next();
      double n = 0;
      if (!number(n, "a channel count")) return false;
      if (n != std::floor(n) || n < 0 || n > 6)
        return fail(ct->line, "a joint has 0 to 6 channels");
      for (int i = 0; i < static_cast<int>(n); ++i) {
        auto c = next();
        if (!c) return fail(line_, "unexpected end of file in CHANNELS");
        static constexpr BvhChannel all[] = {BvhChannel::Xposition, BvhChannel::Yposition,
                                             BvhChannel::Zposition, BvhChannel::Xrotation,
                                             BvhChannel::Yrotation, BvhChannel::Zrotation};
        bool found = false;
        for (BvhChannel k : all) {
          if (iequals(c->text, channel_name(k))) {
            for (BvhChannel seen : j.channels)
              if (seen == k) return fail(c->line, "channel " + std::string(c->text) + " twice");
            j.channels.push_back(k);
            found = true;
          }
        }
        if (!found)
          return fail(c->line, "unknown channel \"" + std::string(c->text) +
                                   "\"; expected Xposition ... Zrotation");
      }
    }
    j.first_channel = f.channel_count;
    f.channel_count += j.channels.size();
    const int self = static_cast<int>(f.joints.size());
    f.joints.push_back(std::move(j));
    for (;;) {
      auto t = next();
      if (!t) return fail(line_, "unexpected end of file; expected JOINT, End Site or }");
      if (t->text == "}") return true;
      if (iequals(t->text, "JOINT")) {
        if (!joint(f, self, t->line, depth + 1)) return false;
      } else if (iequals(t->text, "End")) {
        rest_of_line();  // "Site" and any name after it
        glm::dvec3 e;
        if (!expect("{") || !expect("OFFSET") || !vec3(e) || !expect("}")) return false;
        f.joints[static_cast<std::size_t>(self)].end_site = e;
      } else {
        return fail(t->line,
                    "expected JOINT, End Site or }, found \"" + std::string(t->text) + "\"");
      }
    }
  }

  bool motion(BvhFile& f) {
    if (!expect("MOTION") || !expect("Frames:")) return false;
    double frames = 0;
    const std::size_t frames_line = line_;
    if (!number(frames, "the frame count")) return false;
    if (frames != std::floor(frames) || frames < 0)
      return fail(frames_line, "the frame count must be a whole number");
    if (!expect("Frame") || !expect("Time:")) return false;
    const std::size_t time_line = line_;
    if (!number(f.frame_time, "the frame time")) return false;
    if (!(f.frame_time > 0.0)) return fail(time_line, "the frame time must be positive");
    const double total = frames * static_cast<double>(f.channel_count);
    if (total > static_cast<double>(kMaxValues))
      return fail(frames_line, "more than " + std::to_string(kMaxValues) + " motion values");
    const auto n = static_cast<std::size_t>(frames);
    f.frames.assign(n, std::vector<double>(f.channel_count));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < f.channel_count; ++c)
        if (!number(f.frames[i][c], "a motion value")) return false;
    if (auto t = next())
      return fail(t->line, "more motion values than \"Frames: " + std::to_string(n) + "\" says");
    return true;
  }
};

glm::dquat axis_rotation(BvhChannel c, double degrees) {
  const double a = degrees * glm::pi<double>() / 180.0;
  const double s = std::sin(0.5 * a), co = std::cos(0.5 * a);
  switch (c) {
    case BvhChannel::Xrotation:
      return {co, s, 0.0, 0.0};
    case BvhChannel::Yrotation:
      return {co, 0.0, s, 0.0};
    case BvhChannel::Zrotation:
      return {co, 0.0, 0.0, s};
    default:
      return {1.0, 0.0, 0.0, 0.0};
  }
}

}  // namespace

std::string_view channel_name(BvhChannel c) {
  switch (c) {
    case BvhChannel::Xposition:
      return "Xposition";
    case BvhChannel::Yposition:
      return "Yposition";
    case BvhChannel::Zposition:
      return "Zposition";
    case BvhChannel::Xrotation:
      return "Xrotation";
    case BvhChannel::Yrotation:
      return "Yrotation";
    case BvhChannel::Zrotation:
      return "Zrotation";
  }
  return "?";
}

int BvhFile::find(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

BvhReadResult read_bvh(std::string_view text) { return Reader(text).run(); }

glm::dquat local_rotation(const BvhFile& b, std::size_t f, std::size_t j) {
  const BvhJoint& joint = b.joints[j];
  glm::dquat q(1.0, 0.0, 0.0, 0.0);
  for (std::size_t i = 0; i < joint.channels.size(); ++i) {
    const BvhChannel c = joint.channels[i];
    if (c == BvhChannel::Xrotation || c == BvhChannel::Yrotation || c == BvhChannel::Zrotation)
      q = q * axis_rotation(c, b.frames[f][joint.first_channel + i]);
  }
  return q;
}

glm::dvec3 local_position(const BvhFile& b, std::size_t f, std::size_t j) {
  const BvhJoint& joint = b.joints[j];
  glm::dvec3 p(0.0);
  for (std::size_t i = 0; i < joint.channels.size(); ++i) {
    const double v = b.frames[f][joint.first_channel + i];
    switch (joint.channels[i]) {
      case BvhChannel::Xposition:
        p.x = v;
        break;
      case BvhChannel::Yposition:
        p.y = v;
        break;
      case BvhChannel::Zposition:
        p.z = v;
        break;
      default:
        break;
    }
  }
  return p;
}

}  // namespace engine::exports
