#include "server/scores/notation.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <variant>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "engine/rules/preset.hpp"
#include "engine/rules/stave.hpp"
#include "engine/score/vocabulary.hpp"
#include "server/scores/volume.hpp"

namespace server::scores {

namespace {

using engine::rules::PoseSpec;
using engine::score::Depth;
using engine::score::Extremity;
using engine::score::Side;
using engine::skeleton::JointId;
using nlohmann::json;

constexpr const char* kExtremityNames[4] = {"right-hand", "left-hand", "right-foot", "left-foot"};
constexpr const char* kBendNames[4] = {"right-elbow", "left-elbow", "right-knee", "left-knee"};
// A centre rotation smaller than this fraction of its range is not worth a word.
constexpr float kCentreWordMin = 0.02f;
// A named-feet foot this far (metres) ahead of or behind the hips' plane is written front/behind.
constexpr float kFootDepthM = 0.07f;

double round_to(double v, double step) { return std::round(v / step) * step; }

const char* depth_name(Depth d) {
  switch (d) {
    case Depth::front:
      return "front";
    case Depth::behind:
      return "behind";
    case Depth::level:
      break;
  }
  return "level";
}

const char* side_name(Side s) { return s == Side::right ? "right" : "left"; }

std::string spaced(std::string_view hyphenated) {
  std::string out(hyphenated);
  std::replace(out.begin(), out.end(), '-', ' ');
  return out;
}

// ---- plain words -----------------------------------------------------------------------------

std::string height_words(double h, bool foot) {
  if (h < 1.5) return foot ? "on the floor" : "low";
  if (h < 2.5) return "at the knee";
  if (h < 3.5) return "at the waist";
  if (h < 4.5) return "at the shoulder";
  if (h < 5.5) return "at the head";
  return "above the head";
}

std::string place_words(const engine::score::StavePoint& p, bool foot) {
  std::string w = height_words(p.height, foot);
  if (p.depth == Depth::front) w += ", in front";
  else if (p.depth == Depth::behind) w += ", behind";
  else if (std::abs(p.width) >= 0.3) w += p.width < 0 ? ", crossed" : ", to the side";
  return w;
}

std::string arms_words(const PoseSpec& s, engine::score::Style style) {
  using P = engine::score::ArmPosition;
  if (s.arms) {
    const auto name = engine::score::arm_name_for(style, s.arms->position);
    std::string w = name ? spaced(*name) : "a named position";
    const char* side = side_name(s.arms->side);
    switch (s.arms->position) {
      case P::third:
      case P::fourth_en_avant:
      case P::fourth_en_haut:
        w += std::string(", ") + side + " arm in fifth";
        break;
      case P::first_arabesque:
      case P::second_arabesque:
      case P::third_arabesque:
        w += std::string(", ") + side + " arm forward";
        break;
      default:
        break;
    }
    return w;
  }
  auto hand = [&](Extremity e) {
    const auto& x = s.ext[engine::rules::ext_index(e)];
    std::string w = place_words(x.point, false);
    if (x.hand_contact == engine::score::HandContact::on_hip) w += ", on the hip";
    if (x.hand_contact == engine::score::HandContact::on_shoulder) w += ", on the shoulder";
    return w;
  };
  const std::string right = hand(Extremity::right_hand);
  const std::string left = hand(Extremity::left_hand);
  if (right == left) return "both hands " + right;
  return "right hand " + right + ", left hand " + left;
}

std::string contact_words(engine::score::FootContact c) {
  switch (c) {
    case engine::score::FootContact::demi_pointe:
      return " on demi-pointe";
    case engine::score::FootContact::pointe:
      return " on pointe";
    default:
      return "";
  }
}

std::string feet_words(const PoseSpec& s) {
  const auto& r = s.ext[engine::rules::ext_index(Extremity::right_foot)];
  const auto& l = s.ext[engine::rules::ext_index(Extremity::left_foot)];
  if (s.feet && r.from_named_feet && l.from_named_feet) {
    constexpr const char* kNames[] = {"first", "second", "third", "fourth", "fifth"};
    std::string w = std::string("feet in ") + kNames[static_cast<int>(s.feet->position)];
    if (s.feet->position >= engine::score::FeetPosition::third)
      w += std::string(", ") + side_name(s.feet->front) + " foot front";
    return w;
  }
  std::string w;
  for (Extremity e : {Extremity::right_foot, Extremity::left_foot}) {
    const auto& x = s.ext[engine::rules::ext_index(e)];
    const char* side = e == Extremity::right_foot ? "right" : "left";
    if (!w.empty()) w += ", ";
    if (x.from_named_feet || (x.support && x.point.height < 1.5))
      w += std::string("standing on the ") + side + " foot" +
           (s.releve ? std::string() : contact_words(x.foot_contact));  // a relevé says it
    else
      w += std::string(side) + " foot " + place_words(x.point, true);
  }
  return w;
}

void centre_words(std::vector<std::string>& out, const char* part,
                  const engine::rules::CentreState& c) {
  const std::string p(part);
  if (std::abs(c.tilt) >= kCentreWordMin)
    out.push_back(p + (p == "head" ? " inclined " : " tilted ") + (c.tilt > 0 ? "left" : "right"));
  if (std::abs(c.turn) >= kCentreWordMin)
    out.push_back(p + " turned " + (c.turn > 0 ? "left" : "right"));
  if (std::abs(c.bend) >= kCentreWordMin)
    out.push_back(p + (c.bend > 0 ? " bent forward" : " arched back"));
}

std::string facing_words(engine::score::Facing f) {
  using F = engine::score::Facing;
  switch (f) {
    case F::front:
      return "";
    case F::front_right:
      return "facing the front right corner";
    case F::right:
      return "facing right";
    case F::back_right:
      return "facing the back right corner";
    case F::back:
      return "facing the back";
    case F::back_left:
      return "facing the back left corner";
    case F::left:
      return "facing left";
    case F::front_left:
      return "facing the front left corner";
  }
  return "";
}

// ---- reading the solved pose back onto the stave -----------------------------------------------

engine::score::StavePoint solved_foot(const engine::rules::WorldPose& w,
                                      const engine::skeleton::Measures& m, Extremity e) {
  const bool right = e == Extremity::right_foot;
  const glm::vec3 ankle = w.pos[engine::skeleton::index(right ? JointId::rightFoot : JointId::leftFoot)];
  const glm::vec3 hips = w.pos[engine::skeleton::index(JointId::hips)];
  glm::vec3 fwd = w.rot[engine::skeleton::index(JointId::hips)] * glm::vec3(0.0f, 0.0f, 1.0f);
  fwd.y = 0.0f;
  const float n = std::hypot(fwd.x, fwd.z);
  fwd = n > 1e-6f ? fwd / n : glm::vec3(0.0f, 0.0f, 1.0f);
  const glm::vec3 left(fwd.z, 0.0f, -fwd.x);  // up x forward: the dancer's left
  const glm::vec3 d = ankle - hips;
  const float outward = (right ? -1.0f : 1.0f) * (d.x * left.x + d.z * left.z);
  const float forward = d.x * fwd.x + d.z * fwd.z;
  const auto& leg = m.leg(right ? engine::skeleton::Side::right : engine::skeleton::Side::left);
  engine::score::StavePoint p;
  p.height = engine::rules::stave_height(m, std::max(0.0f, ankle.y - m.foot.ankle_height));
  p.width = std::clamp(outward / std::max(1e-3f, leg.lateral_reach), -1.0f, 1.0f);
  p.depth = forward > kFootDepthM ? Depth::front : forward < -kFootDepthM ? Depth::behind : Depth::level;
  return p;
}

const char* facing_name(engine::score::Facing f) {
  using F = engine::score::Facing;
  switch (f) {
    case F::front:
      return "front";
    case F::front_right:
      return "front-right";
    case F::right:
      return "right";
    case F::back_right:
      return "back-right";
    case F::back:
      return "back";
    case F::back_left:
      return "back-left";
    case F::left:
      return "left";
    case F::front_left:
      return "front-left";
  }
  return "front";
}

json centre_json(const engine::rules::CentreState& c) {
  return {{"tilt", round_to(c.tilt, 0.01)},
          {"turn", round_to(c.turn, 0.01)},
          {"bend", round_to(c.bend, 0.01)},
          {"line", c.pos.line}};
}

json vec_json(const glm::vec3& v) {
  return json::array({round_to(v.x, 0.001), round_to(v.y, 0.001), round_to(v.z, 0.001)});
}

json point_json(const engine::score::StavePoint& p) {
  return {{"height", round_to(p.height, 0.01)},
          {"width", round_to(p.width, 0.01)},
          {"depth", depth_name(p.depth)}};
}

// ---- the source ------------------------------------------------------------------------------

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t at = 0;
  while (at <= text.size()) {
    std::size_t nl = text.find('\n', at);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view l = text.substr(at, nl - at);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    out.push_back(l);
    at = nl + 1;
  }
  return out;
}

// A line without its comment and surrounding blanks; `comment` gets the comment's text.
std::string code_of(std::string_view line, std::string* comment = nullptr) {
  bool quoted = false;
  std::size_t end = line.size();
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') quoted = !quoted;
    if (line[i] == '#' && !quoted) {
      end = i;
      break;
    }
  }
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return std::string(s);
  };
  if (comment) *comment = end < line.size() ? trim(line.substr(end + 1)) : std::string();
  return trim(line.substr(0, end));
}

}  // namespace

std::string pose_words(const PoseSpec& s, engine::score::Style style) {
  std::vector<std::string> parts{arms_words(s, style), feet_words(s)};
  if (s.plie) parts.push_back(*s.plie == engine::score::PlieDepth::grand ? "grand plié" : "demi-plié");
  if (s.releve)
    parts.push_back(*s.releve == engine::score::ReleveHeight::full ? "relevé on full pointe"
                                                                   : "relevé on demi-pointe");
  if (s.elevation_m > 0.0f) parts.push_back("in the air");
  centre_words(parts, "head", s.head);
  centre_words(parts, "body", s.body);
  centre_words(parts, "pelvis", s.pelvis);
  if (auto f = facing_words(s.facing); !f.empty()) parts.push_back(f);
  if (s.turns) {
    constexpr const char* kTurns[] = {"", "a single", "a double", "a triple", "a quadruple"};
    const std::string how = s.turns < 5 ? std::string(kTurns[s.turns]) + " turn"
                                        : std::to_string(s.turns) + " turns";
    parts.push_back(how + " to the " + side_name(s.turn_dir));
  }
  std::string out;
  for (const auto& p : parts) {
    if (p.empty()) continue;
    if (!out.empty()) out += ", ";
    out += p;
  }
  return out;
}

std::string notation_json(const engine::score::Score& score, std::string_view text,
                          const engine::motion::Motion& motion,
                          const std::vector<std::vector<engine::rules::KeyPoseAt>>& keys,
                          const std::vector<Volume>& volumes) {
  const auto& skeleton = motion.skeleton();
  const auto& timing = motion.timing();
  const auto& preset = engine::rules::preset(score.header.style);
  const auto specs = engine::rules::accumulate(score, preset);
  const auto measures = engine::skeleton::measure(skeleton);
  const auto source = split_lines(text);
  auto source_line = [&](std::uint32_t n, std::string* comment = nullptr) {
    return n >= 1 && n <= source.size() ? code_of(source[n - 1], comment) : std::string();
  };

  json dancers = json::array();
  for (std::size_t d = 0; d < keys.size(); ++d) {
    const auto& decl = score.header.dancers[d];
    json list = json::array();
    for (std::size_t k = 0; k < keys[d].size(); ++k) {
      const auto& key = keys[d][k];
      const engine::rules::PoseSpec* spec = nullptr;
      if (d < specs.size())
        for (const auto& fs : specs[d])
          if (fs.frame == key.frame) spec = &fs.spec;
      if (!spec || !key.frame) continue;
      const auto& f = *key.frame;
      const auto world = engine::rules::world_pose(skeleton, key.pose);

      json signs = json::object();
      json bends = json::object();
      for (std::size_t e = 0; e < 4; ++e) {
        const auto& x = spec->ext[e];
        const bool hand = e < 2;
        const char* by = "sign";
        engine::score::StavePoint p = x.point;
        if (hand && spec->arms) by = "arms";
        if (!hand && x.from_named_feet) {
          by = "feet";
          p = solved_foot(world, measures, static_cast<Extremity>(e));
        }
        json s = point_json(p);
        s["by"] = by;
        s["line"] = x.pos.line;
        if (!hand) {
          s["support"] = x.support;
          using C = engine::score::FootContact;
          constexpr const char* kContacts[] = {"none", "flat", "demi-pointe", "pointe", "touch"};
          if (x.foot_contact != C::none) s["contact"] = kContacts[static_cast<int>(x.foot_contact)];
        } else if (x.hand_contact != engine::score::HandContact::none) {
          s["contact"] = x.hand_contact == engine::score::HandContact::on_hip ? "on-hip" : "on-shoulder";
        }
        signs[kExtremityNames[e]] = std::move(s);
        if (x.bend) {
          json b = point_json(*x.bend);
          b["line"] = x.bend_pos.line;
          bends[kBendNames[e]] = std::move(b);
        }
      }

      std::set<std::uint32_t> own;
      for (const auto& st : f.statements)
        own.insert(std::visit([](const auto& v) { return v.pos.line; }, st));
      json lines = json::array();
      for (auto n : own)
        if (n) lines.push_back({{"line", n}, {"text", source_line(n)}});
      std::string comment;
      const std::string frame_text = source_line(f.pos.line, &comment);

      json entry = {{"index", k},
                    {"time", timing.time_of(f.bar, f.count)},
                    {"bar", f.bar},
                    {"count", f.count},
                    {"frame", {{"line", f.pos.line}, {"text", frame_text}}},
                    {"lines", std::move(lines)},
                    {"signs", std::move(signs)},
                    {"bends", std::move(bends)},
                    {"head", centre_json(spec->head)},
                    {"body", centre_json(spec->body)},
                    {"location", {{"x", round_to(spec->location_x, 0.001)},
                                  {"z", round_to(spec->location_z, 0.001)},
                                  {"facing", facing_name(spec->facing)}}},
                    {"words", pose_words(*spec, score.header.style)}};
      if (!comment.empty()) entry["frame"]["comment"] = comment;
      list.push_back(std::move(entry));
    }
    json entry = {{"id", decl.id}, {"name", decl.name}, {"keys", std::move(list)}};
    if (d < volumes.size()) {
      const Volume& v = volumes[d];
      entry["volume"] = {{"min", vec_json(v.min)}, {"max", vec_json(v.max)},
                         {"head_y", round_to(v.head_y, 0.001)}};
    }
    dancers.push_back(std::move(entry));
  }
  json out = {{"format", "arabesque.notation/1"},
              {"title", score.header.title},
              {"dancers", std::move(dancers)}};
  return out.dump();
}

}  // namespace server::scores
