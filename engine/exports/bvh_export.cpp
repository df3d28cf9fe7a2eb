#include "engine/exports/bvh_export.hpp"

#include <charconv>
#include <cmath>
#include <vector>

#include <glm/gtc/constants.hpp>
#include <glm/mat3x3.hpp>

#include "engine/exports/frame_grid.hpp"

namespace engine::exports {
namespace {

using skeleton::JointId;
using skeleton::kJointCount;

constexpr double kDeg = 180.0 / glm::pi<double>();

// Fixed-point, 6 decimals, '.' whatever the locale; never "-0.000000".
void number(std::string& out, double v) {
  if (!std::isfinite(v)) v = 0.0;
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  if (ec != std::errc()) {
    out += "0.000000";
    return;
  }
  std::string_view s(buf, static_cast<std::size_t>(p - buf));
  if (s == "-0.000000") s = "0.000000";
  out += s;
}

// A float as the decimal it was written as (0.95f -> 0.95, not 0.949999988), so that a change
// of units prints 95.000000 cm rather than 94.999999.
double decimal(float f) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, f);
  double d = f;
  if (ec == std::errc()) std::from_chars(buf, p, d);
  return d;
}
glm::dvec3 decimal(const glm::vec3& v) { return {decimal(v.x), decimal(v.y), decimal(v.z)}; }

void vec(std::string& out, glm::dvec3 v) {
  number(out, v.x);
  out += ' ';
  number(out, v.y);
  out += ' ';
  number(out, v.z);
}

struct Writer {
  const skeleton::Skeleton& s;
  double scale;
  std::span<const std::string> names;  // empty, or kJointCount (an empty one: the VRM name)
  std::array<std::vector<std::size_t>, kJointCount> children;
  std::vector<std::size_t> order;  // joints in file (depth-first) order
  std::string out;

  void tabs(int depth) { out.append(static_cast<std::size_t>(depth), '\t'); }
  void joint(std::size_t j, int depth) {
    order.push_back(j);
    tabs(depth);
    out += j == 0 ? "ROOT " : "JOINT ";
    if (j < names.size() && !names[j].empty())
      out += names[j];
    else
      out += skeleton::name(static_cast<JointId>(j));
    out += '\n';
    tabs(depth);
    out += "{\n";
    tabs(depth + 1);
    out += "OFFSET ";
    vec(out, j == 0 ? glm::dvec3(0.0) : decimal(s.offset[j]) * scale);
    out += '\n';
    tabs(depth + 1);
    out += j == 0 ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                  : "CHANNELS 3 Zrotation Xrotation Yrotation\n";
    for (std::size_t c : children[j]) joint(c, depth + 1);
    if (children[j].empty()) {
      tabs(depth + 1);
      out += "End Site\n";
      tabs(depth + 1);
      out += "{\n";
      tabs(depth + 2);
      out += "OFFSET ";
      vec(out, decimal(s.tip[j]) * scale);
      out += '\n';
      tabs(depth + 1);
      out += "}\n";
    }
    tabs(depth);
    out += "}\n";
  }
};

// The equivalent of `a` (degrees) nearest to `ref`, by whole turns.
double unwrap(double a, double ref) { return a + 360.0 * std::round((ref - a) / 360.0); }

// {z, x, y} in degrees, the equivalent triple closest to `prev` (nullptr: the principal one).
glm::dvec3 continuous_euler(const glm::dvec3& principal, const glm::dvec3* prev) {
  if (!prev) return principal;
  // Rz(z) Rx(x) Ry(y) == Rz(z + 180) Rx(180 - x) Ry(y + 180).
  const glm::dvec3 alt(principal.x + 180.0, 180.0 - principal.y, principal.z + 180.0);
  glm::dvec3 best{};
  double best_cost = INFINITY;
  for (const glm::dvec3& c : {principal, alt}) {
    const glm::dvec3 u(unwrap(c.x, prev->x), unwrap(c.y, prev->y), unwrap(c.z, prev->z));
    const double cost = std::abs(u.x - prev->x) + std::abs(u.y - prev->y) + std::abs(u.z - prev->z);
    if (cost < best_cost) {
      best_cost = cost;
      best = u;
    }
  }
  return best;
}

}  // namespace

glm::dvec3 euler_zxy(const glm::dquat& q_in) {
  const glm::dquat q = glm::normalize(q_in);
  const glm::dmat3 m = glm::mat3_cast(q);  // m[column][row]
  // R = Rz Rx Ry: r20 = -cos x sin y, r22 = cos x cos y. y from those (ill-conditioned only at
  // the gimbal, where any y will do), then z and x from N = R Ry(-y) = Rz Rx, whose elements
  // n00 = cos z, n10 = sin z, n21 = sin x, n22 = cos x are well-conditioned: the rounding in y
  // is absorbed by z, so the triple composes back to R to machine precision everywhere.
  const double y = std::atan2(-m[0][2], m[2][2]);
  const glm::dmat3 n = m * glm::mat3_cast(glm::angleAxis(-y, glm::dvec3(0.0, 1.0, 0.0)));
  const double z = std::atan2(n[0][1], n[0][0]);
  const double x = std::atan2(n[1][2], n[2][2]);
  return {z, x, y};
}

std::string write_bvh(const skeleton::Skeleton& s, std::span<const BvhFrame> frames,
                      double frame_time, double units_per_metre,
                      std::span<const std::string> names) {
  Writer w{s, units_per_metre, names, {}, {}, {}};
  for (std::size_t j = 1; j < kJointCount; ++j) {
    const auto p = skeleton::parent(static_cast<JointId>(j));
    w.children[static_cast<std::size_t>(p)].push_back(j);
  }
  w.out.reserve(8192 + frames.size() * (kJointCount * 3 + 3) * 12);
  w.out += "HIERARCHY\n";
  w.joint(0, 0);
  w.out += "MOTION\nFrames: ";
  w.out += std::to_string(frames.size());
  w.out += "\nFrame Time: ";
  {
    char buf[64];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, frame_time, std::chars_format::fixed, 9);
    w.out.append(buf, ec == std::errc() ? static_cast<std::size_t>(p - buf) : 0);
  }
  w.out += '\n';

  std::array<glm::dvec3, kJointCount> prev{};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const BvhFrame& fr = frames[f];
    vec(w.out, decimal(fr.root) * units_per_metre);
    for (std::size_t j : w.order) {
      const glm::dquat q(fr.local[j].w, fr.local[j].x, fr.local[j].y, fr.local[j].z);
      const glm::dvec3 e = continuous_euler(euler_zxy(q) * kDeg, f > 0 ? &prev[j] : nullptr);
      prev[j] = e;
      w.out += ' ';
      vec(w.out, e);  // z x y, the channel order
    }
    w.out += '\n';
  }
  return std::move(w.out);
}

std::string export_bvh(const motion::Motion& m, const BvhOptions& o) {
  const double fps = o.fps > 0.0 && std::isfinite(o.fps) ? o.fps : 30.0;
  const std::size_t n = last_frame(std::max(0.0, m.duration()), fps) + 1;
  std::vector<BvhFrame> frames(n);
  for (std::size_t i = 0; i < n; ++i)
    m.sample(o.dancer, frame_time(i, fps), o.effort, frames[i].local, frames[i].root);
  return write_bvh(m.skeleton(), frames, 1.0 / fps, o.units_per_metre, o.joint_names);
}

}  // namespace engine::exports
