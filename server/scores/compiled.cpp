#include "server/scores/compiled.hpp"

#include <cmath>
#include <string_view>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "engine/exports/pose_json.hpp"
#include "engine/pipeline/pipeline.hpp"
#include "engine/score/parser.hpp"
#include "engine/skeleton/skeleton.hpp"
#include "server/scores/notation.hpp"

namespace server::scores {

namespace {
using namespace engine;
}  // namespace

// Motion keeps data per key and per distinct pair of consecutive key poses (transitions between
// the same two poses share their arcs): both are counted, pairs by a hash of the two poses'
// rotations (a collision only makes the estimate a pair smaller).
std::size_t estimated_motion_bytes(const motion::Motion& m) {
  auto pose_hash = [](const auto& local) {
    return std::hash<std::string_view>{}(
        std::string_view(reinterpret_cast<const char*>(local.data()), sizeof local));
  };
  std::size_t keys = 0;
  std::unordered_set<std::size_t> pairs;
  for (std::size_t d = 0; d < m.dancer_count(); ++d) {
    const auto& track = m.dancer(d);
    keys += track.keys.size();
    for (std::size_t k = 0; k + 1 < track.keys.size(); ++k)
      pairs.insert(pose_hash(track.keys[k].pose.local) * 31u +
                   pose_hash(track.keys[k + 1].pose.local));
  }
  return keys * kBytesPerKey + pairs.size() * kBytesPerPair;
}

CompileResult compile(std::string_view text, std::string_view file_name,
                      const skeleton::Skeleton* body) {
  CompileResult out;
  auto parsed = score::parse(text, file_name);
  if (!parsed.score) {
    out.errors = std::move(parsed.errors);
    return out;
  }
  std::uint32_t bar_count = 1;
  for (const auto& b : parsed.score->bars) bar_count = std::max(bar_count, b.number);
  for (const auto& f : parsed.score->frames) bar_count = std::max(bar_count, f.bar);
  if (bar_count > kMaxBars) {
    score::Diagnostic d;
    d.file = std::string(file_name);
    for (const auto& f : parsed.score->frames)
      if (f.bar == bar_count) d.pos = f.pos;
    d.message = "the score reaches bar " + std::to_string(bar_count) +
                "; the service takes scores of at most " + std::to_string(kMaxBars) + " bars";
    out.errors.push_back(std::move(d));
    return out;
  }
  pipeline::Options o;
  o.skeleton = body;
  pipeline::Result r = pipeline::run(std::move(*parsed.score), o);
  if (!r.ok()) {
    out.errors = std::move(r.errors);
    return out;
  }
  auto c = std::make_shared<Compiled>();
  c->score = std::move(*r.score);  // the keys' frame pointers move with the frames' storage
  c->keys = std::move(r.keys);
  c->motion = std::move(*r.motion);
  c->warnings = r.warnings.size();
  const score::Score& s = c->score;
  c->title = s.header.title;
  const motion::Timing& timing = c->motion.timing();
  // bar times follow the score's music markers (engine/motion/timing.hpp)
  for (std::uint32_t b = 1; b <= bar_count; ++b) {
    const double start = timing.time_of(b, 1.0);
    c->timeline.bars.push_back(proto::Bar{static_cast<int>(b), start,
                                          timing.time_of(b + 1, 1.0) - start,
                                          static_cast<int>(timing.counts_per_bar)});
  }
  c->timeline.music_offset = timing.music_offset;
  c->timeline.duration = c->motion.duration();
  for (std::size_t d = 0; d < c->motion.dancer_count(); ++d) {
    const auto& track = c->motion.dancer(d);
    proto::Dancer pd;
    pd.id = track.id;
    pd.name = track.name;
    for (const auto& k : track.keys) pd.key_times.push_back(k.time);
    c->timeline.dancers.push_back(std::move(pd));
  }
  const skeleton::Skeleton& skel = c->motion.skeleton();
  for (std::size_t j = 0; j < skeleton::kJointCount; ++j) {
    const auto id = static_cast<skeleton::JointId>(j);
    proto::Joint pj;
    pj.name = std::string(skeleton::name(id));
    pj.parent = skeleton::parent(id);
    pj.offset = {skel.offset[j].x, skel.offset[j].y, skel.offset[j].z};
    c->joints.push_back(std::move(pj));
  }
  for (std::size_t d = 0; d < c->motion.dancer_count(); ++d)
    c->volumes.push_back(dancer_volume(c->motion, d));
  c->bytes = sizeof(Compiled) + text.size() + c->timeline.bars.size() * sizeof(proto::Bar) +
             c->volumes.size() * sizeof(Volume) + estimated_motion_bytes(c->motion);
  out.compiled = std::move(c);
  return out;
}

std::string Compiled::summary_json() const {
  nlohmann::json j;
  j["title"] = title;
  j["dancers"] = nlohmann::json::array();
  for (const auto& d : timeline.dancers) j["dancers"].push_back({{"id", d.id}, {"name", d.name}});
  j["bars"] = timeline.bars.size();
  j["duration"] = timeline.duration;
  j["warnings"] = warnings;
  return j.dump();
}

std::string Compiled::poses_json() const {
  const auto frames = exports::key_frames(score, motion.timing(), keys);
  return exports::pose_json(motion.skeleton(), frames, score.file);
}

std::string Compiled::notation_json(std::string_view text) const {
  return scores::notation_json(score, text, motion, keys, volumes);
}

}  // namespace server::scores
