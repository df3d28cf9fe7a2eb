#include "engine/exports/pose_json.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

namespace engine::exports {
namespace {

double round6(double v) { return std::round(v * 1e6) / 1e6; }

std::string_view code_name(rules::WarningCode c) {
  using W = rules::WarningCode;
  switch (c) {
    case W::joint_limit: return "joint_limit";
    case W::unreachable: return "unreachable";
    case W::width_mismatch: return "width_mismatch";
    case W::below_floor: return "below_floor";
    case W::legs_intersect: return "legs_intersect";
    case W::hands_too_close: return "hands_too_close";
    case W::no_support: return "no_support";
    case W::support_unreachable: return "support_unreachable";
    case W::arabesque_arms: return "arabesque_arms";
  }
  return "unknown";
}

}  // namespace

std::vector<PoseFrame> key_frames(const score::Score& s, const motion::Timing& timing,
                                  const std::vector<std::vector<rules::KeyPoseAt>>& keys) {
  std::vector<PoseFrame> frames;
  std::vector<std::size_t> next(keys.size(), 0);
  for (;;) {
    double t = INFINITY;
    for (std::size_t d = 0; d < keys.size(); ++d)
      if (next[d] < keys[d].size()) {
        const auto* f = keys[d][next[d]].frame;
        t = std::min(t, timing.time_of(f->bar, f->count));
      }
    if (!std::isfinite(t)) break;
    PoseFrame pf;
    pf.time = t;
    pf.key = true;
    for (std::size_t d = 0; d < keys.size(); ++d) {
      if (next[d] >= keys[d].size()) continue;
      const auto& k = keys[d][next[d]];
      if (std::abs(timing.time_of(k.frame->bar, k.frame->count) - t) > 1e-9) continue;
      pf.bar = k.frame->bar;
      pf.count = k.frame->count;
      pf.dancers.push_back({s.header.dancers[d].id, &k.pose});
      ++next[d];
    }
    frames.push_back(std::move(pf));
  }
  return frames;
}

std::string pose_json(const skeleton::Skeleton& s, std::span<const PoseFrame> frames,
                      std::string_view file) {
  using nlohmann::json;
  json doc;
  doc["format"] = "arabesque.pose/1";
  json skel = json::array();
  for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
    const auto j = static_cast<skeleton::JointId>(i);
    const std::int8_t p = skeleton::parent(j);
    skel.push_back({{"name", skeleton::name(j)},
                    {"parent", p == skeleton::kNoParent
                                   ? json(nullptr)
                                   : json(skeleton::name(static_cast<skeleton::JointId>(p)))}});
  }
  doc["skeleton"] = std::move(skel);
  json out_frames = json::array();
  for (const PoseFrame& f : frames) {
    json dancers = json::object();
    for (const DancerPose& d : f.dancers) {
      const rules::WorldPose w = rules::world_pose(s, *d.pose);
      json joints = json::object();
      for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
        const glm::vec3 p = w.pos[i];
        const glm::quat q = d.pose->local[i];
        joints[std::string(skeleton::name(static_cast<skeleton::JointId>(i)))] = {
            {"p", {round6(p.x), round6(p.y), round6(p.z)}},
            {"q", {round6(q.x), round6(q.y), round6(q.z), round6(q.w)}}};
      }
      json warnings = json::array();
      for (const rules::Warning& wn : d.pose->warnings) {
        warnings.push_back({{"line", wn.pos.line},
                            {"column", wn.pos.column},
                            {"code", code_name(wn.code)},
                            {"joint", skeleton::name(wn.joint)},
                            {"message", std::string(file) + ":" + std::to_string(wn.pos.line) +
                                            ":" + std::to_string(wn.pos.column) + ": " +
                                            rules::describe(wn)}});
      }
      if (d.pose->warnings.dropped > 0) {
        warnings.push_back({{"code", "more"},
                            {"message", std::to_string(d.pose->warnings.dropped) +
                                            " more warnings not listed"}});
      }
      dancers[std::string(d.id)] = {{"joints", std::move(joints)},
                                    {"warnings", std::move(warnings)}};
    }
    out_frames.push_back({{"time", round6(f.time)},
                          {"bar", f.bar},
                          {"count", round6(f.count)},
                          {"key", f.key},
                          {"dancers", std::move(dancers)}});
  }
  doc["frames"] = std::move(out_frames);
  return doc.dump(1) + "\n";
}

}  // namespace engine::exports
