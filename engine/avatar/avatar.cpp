#include "engine/avatar/avatar.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

namespace engine::avatar {
namespace {

using skeleton::index;
using skeleton::JointId;
using skeleton::Side;
using J = JointId;

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// ---- Skin weights ---------------------------------------------------------------------------

struct Weights {
  std::array<J, 8> j{};
  std::array<float, 8> w{};
  int n = 0;

  Weights() = default;
  explicit Weights(J a) { add(a, 1.0f); }
  void add(J joint, float weight) {
    if (weight <= 0.0f) return;
    for (int i = 0; i < n; ++i) {
      if (j[i] == joint) {
        w[i] += weight;
        return;
      }
    }
    if (n < 8) {
      j[n] = joint;
      w[n] = weight;
      ++n;
    }
  }
  // this * (1 - t) + other * t
  Weights mix(const Weights& other, float t) const {
    Weights out;
    for (int i = 0; i < n; ++i) out.add(j[i], w[i] * (1.0f - t));
    for (int i = 0; i < other.n; ++i) out.add(other.j[i], other.w[i] * t);
    return out;
  }
};

// ---- Chains of bones: arc length, direction and weights ----------------------------------------

// A polyline through joint positions. Segment k (points k -> k+1) is driven by drivers[k]; before
// point 0 by `pre`, beyond the last point by `post`. At each point the two drivers on either side
// are blended with a smoothstep over +-blend[k] metres of arc length around s[k] + shift[k]
// (shift empty: 0). A negative shift moves the blend into the parent's side of the joint, so that
// the limb beyond the joint moves rigidly with its bone and keeps its thickness.
struct Chain {
  std::vector<glm::vec3> p;
  std::vector<J> drivers;
  J pre = J::hips, post = J::hips;
  std::vector<float> blend;
  std::vector<float> shift;
  std::vector<float> s;  // arc length at each point

  void finish() {
    s.assign(p.size(), 0.0f);
    for (std::size_t k = 1; k < p.size(); ++k) s[k] = s[k - 1] + glm::distance(p[k], p[k - 1]);
  }
  float length() const { return s.back(); }
  std::size_t segment(float x) const {
    std::size_t k = 0;
    while (k + 2 < p.size() && x > s[k + 1]) ++k;
    return k;
  }
  glm::vec3 dir(std::size_t k) const { return glm::normalize(p[k + 1] - p[k]); }
  glm::vec3 at(float x) const {
    const std::size_t k = segment(x);
    return p[k] + dir(k) * (x - s[k]);
  }
  // The tangent, blended over 3 cm around interior points so rings do not kink.
  glm::vec3 tangent(float x) const {
    const std::size_t k = segment(x);
    glm::vec3 d = dir(k);
    constexpr float r = 0.03f;
    if (k > 0 && x - s[k] < r) {
      d = glm::mix(dir(k - 1), d, 0.5f + 0.5f * smoothstep(-r, r, x - s[k]));
    }
    if (k + 2 < p.size() && s[k + 1] - x < r) {
      d = glm::mix(d, dir(k + 1), 0.5f - 0.5f * smoothstep(-r, r, s[k + 1] - x));
    }
    return glm::normalize(d);
  }
  J driver_left(std::size_t point) const { return point == 0 ? pre : drivers[point - 1]; }
  J driver_right(std::size_t point) const { return point < drivers.size() ? drivers[point] : post; }
  Weights weights(float x) const {
    // The region x falls in.
    std::size_t region = 0;  // 0: before point 0, k: between points k-1 and k, n: beyond
    while (region < p.size() && x >= s[region]) ++region;
    const J base = region == 0 ? pre : driver_right(region - 1);
    Weights w(base);
    for (std::size_t k = 0; k < p.size(); ++k) {
      const float h = blend[k];
      const float c = s[k] + (k < shift.size() ? shift[k] : 0.0f);
      if (h <= 0.0f || std::abs(x - c) >= h) continue;
      const float t = smoothstep(-h, h, x - c);
      Weights a(driver_left(k)), b(driver_right(k));
      return a.mix(b, t);
    }
    return w;
  }
};

// ---- Cross-section profiles -----------------------------------------------------------------

// A cross-section at arc length s: superellipse radii on the semantic axes (u+ / u- / v+ / v-),
// a centre offset (du, dv) and the exponent (2 = ellipse, larger = boxier).
struct Section {
  float s;
  float up, un, vp, vn;
  float du = 0.0f, dv = 0.0f;
  float e = 2.0f;
};

// Cardinal-spline interpolation of the section list at x (clamped to its ends).
Section sample(const std::vector<Section>& secs, float x) {
  if (x <= secs.front().s) return secs.front();
  if (x >= secs.back().s) return secs.back();
  std::size_t i = 0;
  while (secs[i + 1].s < x) ++i;
  const Section& a = secs[i];
  const Section& b = secs[i + 1];
  const float h = b.s - a.s;
  const float t = (x - a.s) / h;
  auto field = [&](auto get) {
    const float pa = get(a), pb = get(b);
    const float ma = i > 0 ? (pb - get(secs[i - 1])) / (b.s - secs[i - 1].s) * h : pb - pa;
    const float mb =
        i + 2 < secs.size() ? (get(secs[i + 2]) - pa) / (secs[i + 2].s - a.s) * h : pb - pa;
    const float t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * pa + (t3 - 2 * t2 + t) * ma + (-2 * t3 + 3 * t2) * pb +
           (t3 - t2) * mb;
  };
  Section out;
  out.s = x;
  out.up = std::max(0.0005f, field([](const Section& c) { return c.up; }));
  out.un = std::max(0.0005f, field([](const Section& c) { return c.un; }));
  out.vp = std::max(0.0005f, field([](const Section& c) { return c.vp; }));
  out.vn = std::max(0.0005f, field([](const Section& c) { return c.vn; }));
  out.du = field([](const Section& c) { return c.du; });
  out.dv = field([](const Section& c) { return c.dv; });
  out.e = a.e + (b.e - a.e) * smoothstep(0.0f, 1.0f, t);
  return out;
}

// What a material or weight callback learns about a vertex or a triangle centroid.
struct VertexInfo {
  glm::vec3 p;  // world position
  float s;      // arc length along the chain
  float u, v;   // semantic offset from the centre line along the u / v hints, metres
  float theta;  // angle around the tube: 0 toward +u hint, pi/2 toward +v hint, radians
  bool beyond;  // past the tube's material boundary (s greater than boundary(theta))
};
using MaterialFn = std::function<Material(const VertexInfo&)>;
using WeightFn = std::function<Weights(const VertexInfo&, const Weights&)>;
// Arc length of a material boundary for the column at semantic angle theta (NaN: none).
using BoundaryFn = std::function<float(float theta)>;

struct Builder {
  Mesh mesh;
  std::vector<Weights> w;  // full weights per vertex, reduced to 4 at the end
  // Per vertex, the part-local texture coordinate: around the part as a fraction of the turn
  // (0..1) and along it in metres. finish() places each part's rectangle in the atlas.
  std::vector<glm::vec2> local_uv;
  // The parts' sizes in metres (largest ring perimeter x length), in build order.
  std::vector<glm::vec2> part_size;
  std::vector<std::uint32_t> part_first;  // first vertex of each part
  // Seam vertex pairs (same position, u = 0 and u = 1): their normals are shared.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> seams;

  std::uint32_t vertex(glm::vec3 p, const Weights& wt, glm::vec2 uv) {
    mesh.positions.push_back(p);
    w.push_back(wt);
    local_uv.push_back(uv);
    return static_cast<std::uint32_t>(mesh.positions.size() - 1);
  }
  void tri(Material m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    auto& t = mesh.triangles[static_cast<std::size_t>(m)];
    t.insert(t.end(), {a, b, c});
  }
};

struct TubeSpec {
  const Chain* chain;
  std::vector<Section> sections;
  glm::vec3 v_hint, u_hint;
  int segments = 24;
  float spacing = 0.012f;  // target ring spacing, metres
  float cap_start = 0.0f;  // rounded end cap lengths (0: flat cap)
  float cap_end = 0.0f;
  MaterialFn material;
  WeightFn weight;      // optional per-vertex override
  BoundaryFn boundary;  // optional: ring vertices snap onto it so material edges are smooth
};

// Sweeps the sections along the chain: rings of `segments` vertices, closed at both ends by
// rounded caps (a few shrinking rings and a pole vertex). Along a material boundary the nearest
// ring vertex of each column is moved onto the boundary and the quads are split along it, so
// the edge between two materials is a smooth line rather than a staircase.
void tube(Builder& b, const TubeSpec& t) {
  const float s0 = t.sections.front().s;
  const float s1 = t.sections.back().s;
  struct RingAt {
    float s;
    float scale;  // radius scale (caps)
    float along;  // extra offset along the tangent (caps)
  };
  std::vector<RingAt> rings;
  const int cap_rings = 3;
  for (int i = cap_rings; i >= 1; --i) {
    const float phi = static_cast<float>(i) / (cap_rings + 1) * glm::half_pi<float>();
    if (t.cap_start > 0.0f) rings.push_back({s0, std::cos(phi), -t.cap_start * std::sin(phi)});
  }
  const int n = std::max(2, static_cast<int>(std::ceil((s1 - s0) / t.spacing)) + 1);
  const float step = (s1 - s0) / static_cast<float>(n - 1);
  for (int i = 0; i < n; ++i) rings.push_back({s0 + step * static_cast<float>(i), 1.0f, 0.0f});
  for (int i = 1; i <= cap_rings; ++i) {
    const float phi = static_cast<float>(i) / (cap_rings + 1) * glm::half_pi<float>();
    if (t.cap_end > 0.0f) rings.push_back({s1, std::cos(phi), t.cap_end * std::sin(phi)});
  }

  const int segs = t.segments;
  const std::size_t nr = rings.size();
  auto angle = [&](float k) { return glm::two_pi<float>() * k / static_cast<float>(segs); };
  // Frame at s: tangent d, v from the hint, u = v x d (so u x v = d and quads face outward);
  // `sign` maps the geometric u to the semantic one (toward u_hint).
  struct Frame {
    glm::vec3 d, u, v;
    float sign;
  };
  auto frame = [&](float x) {
    Frame f;
    f.d = t.chain->tangent(x);
    glm::vec3 v = t.v_hint - glm::dot(t.v_hint, f.d) * f.d;
    f.v = glm::length(v) > 1e-4f ? glm::normalize(v) : glm::normalize(glm::cross(f.d, t.u_hint));
    f.u = glm::cross(f.v, f.d);
    f.sign = glm::dot(f.u, t.u_hint) >= 0.0f ? 1.0f : -1.0f;
    return f;
  };

  // Per column: the ring snapped to the boundary and its arc length.
  std::vector<float> vs(nr * segs);
  std::vector<char> snapped(nr * segs, 0);
  for (std::size_t r = 0; r < nr; ++r) {
    for (int k = 0; k < segs; ++k) vs[r * segs + k] = rings[r].s;
  }
  const std::size_t main_first = t.cap_start > 0.0f ? cap_rings : 0;
  const std::size_t main_last = main_first + static_cast<std::size_t>(n) - 1;
  auto boundary_at = [&](float theta) {
    return t.boundary ? t.boundary(theta) : std::numeric_limits<float>::quiet_NaN();
  };
  // Semantic angle of geometric column k: the geometric u may point against the u hint.
  const float sign0 = frame(0.5f * (s0 + s1)).sign;
  auto semantic_theta = [&](float k) {
    const float th = angle(k);
    return sign0 > 0.0f ? th : glm::pi<float>() - th;
  };
  if (t.boundary) {
    for (int k = 0; k < segs; ++k) {
      const float sb = boundary_at(semantic_theta(static_cast<float>(k)));
      if (!(sb > s0 + 0.3f * step && sb < s1 - 0.3f * step)) continue;
      const auto r = main_first + static_cast<std::size_t>(std::lround((sb - s0) / step));
      if (r < main_first + 1 || r + 1 > main_last) continue;
      vs[r * segs + k] = sb;
      snapped[r * segs + k] = 1;
    }
  }

  // Texture coordinates: each ring's distance along the part from the first ring's centre
  // (cap offsets included), and the turn around it; column `segs` repeats column 0 (the seam)
  // with u = 1.
  std::vector<float> along(nr, 0.0f);
  for (std::size_t r = 1; r < nr; ++r) {
    auto centre = [&](std::size_t q) {
      return t.chain->at(rings[q].s) + t.chain->tangent(rings[q].s) * rings[q].along;
    };
    along[r] = along[r - 1] + glm::length(centre(r) - centre(r - 1));
  }
  const int cols = segs + 1;
  const auto first = static_cast<std::uint32_t>(b.mesh.positions.size());
  std::vector<glm::vec3> centres(nr), tangents(nr);
  for (std::size_t r = 0; r < nr; ++r) {
    for (int kc = 0; kc < cols; ++kc) {
      const int k = kc % segs;
      const float x_s = vs[r * segs + k];
      const Section sec = sample(t.sections, x_s);
      const Frame f = frame(x_s);
      const glm::vec3 c =
          t.chain->at(x_s) + f.d * rings[r].along + f.u * (f.sign * sec.du) + f.v * sec.dv;
      if (k == 0 || !snapped[r * segs]) {
        centres[r] = c;
        tangents[r] = f.d;
      }
      const float ex = 2.0f / sec.e;
      const float th = angle(static_cast<float>(k));
      const float ct = std::cos(th), st = std::sin(th);
      const float x = std::copysign(std::pow(std::abs(ct), ex), ct);
      const float y = std::copysign(std::pow(std::abs(st), ex), st);
      const float xs = f.sign * x;  // semantic u
      const float ru = (xs >= 0.0f ? sec.up : sec.un) * rings[r].scale;
      const float rv = (y >= 0.0f ? sec.vp : sec.vn) * rings[r].scale;
      const glm::vec3 p = c + f.u * (x * ru) + f.v * (y * rv);
      const VertexInfo info{
          p, x_s, xs * ru + sec.du, y * rv + sec.dv, semantic_theta(static_cast<float>(k)), false};
      const Weights ring_w = t.chain->weights(x_s);
      const float v_along = along[r] + (x_s - rings[r].s);  // a snapped vertex moves along
      const std::uint32_t id =
          b.vertex(p, t.weight ? t.weight(info, ring_w) : ring_w,
                   glm::vec2(static_cast<float>(kc) / static_cast<float>(segs), v_along));
      if (kc == segs) b.seams.emplace_back(id - static_cast<std::uint32_t>(segs), id);
    }
  }
  // k in 0..segs: column segs is the seam copy of column 0.
  auto vid = [&](std::size_t ring, int k) {
    return first + static_cast<std::uint32_t>(ring * cols + k);
  };
  float perimeter = 0.0f;
  for (std::size_t r = 0; r < nr; ++r) {
    float sum = 0.0f;
    for (int k = 0; k < segs; ++k)
      sum += glm::length(b.mesh.positions[vid(r, k + 1)] - b.mesh.positions[vid(r, k)]);
    perimeter = std::max(perimeter, sum);
  }
  b.part_first.push_back(first);
  b.part_size.emplace_back(perimeter, along.back());
  auto info_of = [&](std::initializer_list<std::pair<std::size_t, int>> corners) {
    glm::vec3 p(0.0f);
    float sum_s = 0.0f, sum_k = 0.0f;
    for (auto [r, k] : corners) {
      p += b.mesh.positions[vid(r, k)];
      sum_s += vs[r * segs + ((k % segs) + segs) % segs];
      sum_k += static_cast<float>(k);
    }
    const float cnt = static_cast<float>(corners.size());
    p /= cnt;
    const float x_s = sum_s / cnt;
    const float theta = semantic_theta(sum_k / cnt);
    const Frame f = frame(x_s);
    const glm::vec3 c = t.chain->at(x_s);
    const float sb = boundary_at(theta);
    return VertexInfo{p,
                      x_s,
                      f.sign * glm::dot(p - c, f.u),
                      glm::dot(p - c, f.v),
                      theta,
                      !std::isnan(sb) && x_s > sb};
  };
  for (std::size_t r = 0; r + 1 < nr; ++r) {
    for (int k = 0; k < segs; ++k) {
      const std::uint32_t a = vid(r, k), bb = vid(r, k + 1), c = vid(r + 1, k + 1),
                          d = vid(r + 1, k);
      const int k1 = (k + 1) % segs;
      const bool other_diagonal = snapped[r * segs + k1] && snapped[(r + 1) * segs + k];
      if (other_diagonal) {
        b.tri(t.material(info_of({{r, k}, {r, k + 1}, {r + 1, k}})), a, bb, d);
        b.tri(t.material(info_of({{r, k + 1}, {r + 1, k + 1}, {r + 1, k}})), bb, c, d);
      } else {
        b.tri(t.material(info_of({{r, k}, {r, k + 1}, {r + 1, k + 1}})), a, bb, c);
        b.tri(t.material(info_of({{r, k}, {r + 1, k + 1}, {r + 1, k}})), a, c, d);
      }
    }
  }
  // Poles.
  for (int end = 0; end < 2; ++end) {
    const std::size_t r = end == 0 ? 0 : nr - 1;
    const float cap = end == 0 ? t.cap_start : t.cap_end;
    const float pole_step = cap > 0.0f ? cap / (cap_rings + 1) * 0.9f : 0.0f;
    const glm::vec3 pole = centres[r] + tangents[r] * (end == 0 ? -pole_step : pole_step);
    const float ps = rings[r].s;
    const Weights pw = t.chain->weights(ps);
    const VertexInfo pinfo{pole, ps, 0.0f, 0.0f, 0.0f, false};
    const float pole_v = end == 0 ? -pole_step : along.back() + pole_step;
    const std::uint32_t pi =
        b.vertex(pole, t.weight ? t.weight(pinfo, pw) : pw, glm::vec2(0.5f, pole_v));
    for (int k = 0; k < segs; ++k) {
      const VertexInfo mi = info_of({{r, k}, {r, k + 1}});
      if (end == 0) {
        b.tri(t.material(mi), pi, vid(r, k + 1), vid(r, k));
      } else {
        b.tri(t.material(mi), pi, vid(r, k), vid(r, k + 1));
      }
    }
  }
}

Chain chain(std::vector<glm::vec3> p, std::vector<J> drivers, J pre, J post,
            std::vector<float> blend) {
  Chain c;
  c.p = std::move(p);
  c.drivers = std::move(drivers);
  c.pre = pre;
  c.post = post;
  c.blend = std::move(blend);
  c.finish();
  return c;
}

MaterialFn constant(Material m) {
  return [m](const VertexInfo&) { return m; };
}

// ---- The body ---------------------------------------------------------------------------------

struct Body {
  const skeleton::Skeleton& s;
  std::array<glm::vec3, skeleton::kJointCount> rest;
  float k;  // size relative to the default dancer (height / 1.68)
  int segs;
  const AvatarOptions& opt;
  Builder b;

  glm::vec3 at(J j) const { return rest[index(j)]; }
  glm::vec3 tip(J j) const { return rest[index(j)] + s.tip[index(j)]; }

  // Piecewise-linear map from the default dancer's torso heights to this skeleton's.
  float torso_y(float y_default) const {
    const float hip_joint_y = 0.5f * (at(J::leftUpperLeg).y + at(J::rightUpperLeg).y);
    const float shoulder_y = 0.5f * (at(J::leftUpperArm).y + at(J::rightUpperArm).y);
    const std::array<float, 6> from = {0.92f, 0.95f, 1.05f, 1.20f, 1.38f, 1.415f};
    const std::array<float, 6> to = {hip_joint_y,    at(J::hips).y, at(J::spine).y,
                                     at(J::chest).y, shoulder_y,    at(J::neck).y};
    if (y_default <= from[0]) return to[0] + (y_default - from[0]) * k;
    for (std::size_t i = 0; i + 1 < from.size(); ++i) {
      if (y_default <= from[i + 1]) {
        const float t = (y_default - from[i]) / (from[i + 1] - from[i]);
        return to[i] + t * (to[i + 1] - to[i]);
      }
    }
    return to.back() + (y_default - from.back()) * k;
  }

  void torso() {
    const Chain c =
        chain({at(J::hips), at(J::spine), at(J::chest), at(J::neck)}, {J::hips, J::spine, J::chest},
              J::hips, J::neck, {0.0f, 0.05f * k, 0.06f * k, 0.025f * k});
    // Height in the default dancer, half width, front depth, back depth, z shift, exponent.
    struct Row {
      float y, hw, front, back, dz, e;
    };
    const Row rows[] = {
        {0.830f, 0.030f, 0.035f, 0.040f, 0.000f, 2.0f},
        {0.848f, 0.065f, 0.050f, 0.060f, 0.000f, 2.2f},
        {0.878f, 0.132f, 0.072f, 0.088f, -0.004f, 2.3f},
        {0.915f, 0.151f, 0.080f, 0.098f, -0.008f, 2.4f},
        {0.955f, 0.150f, 0.080f, 0.098f, -0.010f, 2.4f},
        {1.000f, 0.136f, 0.074f, 0.084f, -0.010f, 2.4f},
        {1.050f, 0.110f, 0.066f, 0.068f, -0.008f, 2.3f},  // the waist
        {1.110f, 0.116f, 0.070f, 0.071f, -0.008f, 2.3f},
        {1.170f, 0.130f, 0.086f, 0.077f, -0.008f, 2.4f},
        {1.230f, 0.140f, 0.106f, 0.081f, -0.004f, 2.4f},  // the bust
        {1.280f, 0.145f, 0.100f, 0.083f, -0.007f, 2.4f},
        {1.330f, 0.150f, 0.082f, 0.080f, -0.012f, 2.5f},
        {1.370f, 0.150f, 0.066f, 0.070f, -0.015f, 2.5f},
        // the trapezius falls from the neck to the shoulder joints
        {1.400f, 0.135f, 0.056f, 0.064f, -0.016f, 2.4f},
        {1.425f, 0.100f, 0.048f, 0.056f, -0.016f, 2.2f},
        {1.445f, 0.062f, 0.042f, 0.050f, -0.016f, 2.0f},
    };
    // Arc length of a height: the chain is monotonic in y.
    auto s_of = [&](float y) {
      for (std::size_t i = 0; i + 1 < c.p.size(); ++i) {
        if (y <= c.p[i + 1].y || i + 2 == c.p.size()) {
          const float dy = c.p[i + 1].y - c.p[i].y;
          return c.s[i] + (y - c.p[i].y) / dy * (c.s[i + 1] - c.s[i]);
        }
      }
      return 0.0f;
    };
    TubeSpec t;
    t.chain = &c;
    for (const Row& r : rows) {
      t.sections.push_back(Section{s_of(torso_y(r.y)), r.hw * k, r.hw * k, r.front * k, r.back * k,
                                   0.0f, r.dz * k, r.e});
    }
    t.v_hint = glm::vec3(0, 0, 1);
    t.u_hint = glm::vec3(1, 0, 0);
    t.segments = segs * 4 / 3;
    t.spacing = 0.011f * k;
    t.cap_start = 0.012f * k;
    t.cap_end = 0.01f * k;
    const float neck_y = at(J::neck).y;
    const float shoulder_y = 0.5f * (at(J::leftUpperArm).y + at(J::rightUpperArm).y);
    const float kk = k;
    // A camisole leotard: a neckline lowest at the front centre (height above the shoulder
    // joints as a function of the angle around the body), straps over the shoulders.
    t.boundary = [=](float theta) {
      const float f = std::sin(theta), cs = std::cos(theta);
      const float above = (f > 0.0f ? -0.085f + 0.025f * (1.0f - f) : -0.07f) + 0.05f * cs * cs;
      return s_of(shoulder_y + above * kk);
    };
    t.material = [=](const VertexInfo& v) {
      if (!v.beyond) return Material::leotard;
      const float side = glm::degrees(std::acos(std::min(1.0f, std::abs(std::cos(v.theta)))));
      return side > 55.0f && side < 68.5f ? Material::leotard : Material::skin;
    };
    t.weight = [=, this](const VertexInfo& v, const Weights& w) {
      const float x = std::abs(v.u) / kk;
      const bool left = v.p.x > 0.0f;
      // Over the shoulders the clavicles carry the flesh.
      const float sh = smoothstep(0.06f, 0.14f, x) *
                       smoothstep(shoulder_y - 0.08f * kk, shoulder_y - 0.01f * kk, v.p.y) *
                       (1.0f - smoothstep(neck_y, neck_y + 0.03f * kk, v.p.y) * 0.0f);
      Weights out = w;
      if (sh > 0.0f) {
        out = out.mix(Weights(left ? J::leftShoulder : J::rightShoulder), 0.6f * sh);
      }
      // Below the hip joints the thighs pull on the pelvis.
      const float hip_y = at(J::leftUpperLeg).y;
      const float th =
          smoothstep(hip_y + 0.01f * kk, hip_y - 0.08f * kk, v.p.y) * smoothstep(0.02f, 0.10f, x);
      if (th > 0.0f) {
        out = out.mix(Weights(left ? J::leftUpperLeg : J::rightUpperLeg), 0.5f * th);
      }
      return out;
    };
    tube(b, t);
  }

  void neck_and_head() {
    const glm::vec3 neck = at(J::neck), head = at(J::head);
    const float top = s.tip[index(J::head)].y;  // head joint to the top of the head
    const float hk = top / 0.16f;
    {
      const Chain c = chain({neck, head}, {J::neck}, J::chest, J::head, {0.02f * k, 0.02f * k});
      const float L = c.length();
      TubeSpec t;
      t.chain = &c;
      t.sections = {
          {-0.035f * k, 0.056f * k, 0.056f * k, 0.050f * k, 0.056f * k, 0, -0.004f * k},
          {0.0f, 0.050f * k, 0.050f * k, 0.046f * k, 0.050f * k, 0, -0.002f * k},
          {0.5f * L, 0.045f * k, 0.045f * k, 0.043f * k, 0.046f * k},
          {L, 0.044f * k, 0.044f * k, 0.042f * k, 0.045f * k},
          {L + 0.04f * k, 0.042f * k, 0.042f * k, 0.040f * k, 0.042f * k},
      };
      t.v_hint = glm::vec3(0, 0, 1);
      t.u_hint = glm::vec3(1, 0, 0);
      t.segments = segs;
      t.spacing = 0.012f * k;
      t.material = constant(Material::skin);
      tube(b, t);
    }
    // The head, chin to crown, along +Y through the head joint.
    const Chain c =
        chain({head, head + glm::vec3(0, top, 0)}, {J::head}, J::head, J::head, {0.0f, 0.0f});
    struct Row {
      float u, hw, front, back, dz;
    };
    const Row rows[] = {
        {-0.40f, 0.018f, 0.014f, 0.016f, 0.078f}, {-0.36f, 0.034f, 0.026f, 0.034f, 0.066f},
        {-0.27f, 0.050f, 0.040f, 0.054f, 0.050f}, {-0.12f, 0.060f, 0.056f, 0.068f, 0.036f},
        {0.08f, 0.067f, 0.072f, 0.083f, 0.026f},  {0.32f, 0.072f, 0.078f, 0.093f, 0.020f},
        {0.56f, 0.074f, 0.076f, 0.095f, 0.014f},  {0.76f, 0.067f, 0.066f, 0.084f, 0.010f},
        {0.90f, 0.050f, 0.048f, 0.062f, 0.006f},  {0.975f, 0.024f, 0.022f, 0.030f, 0.004f},
    };
    TubeSpec t;
    t.chain = &c;
    for (const Row& r : rows) {
      t.sections.push_back(Section{r.u * top, r.hw * hk, r.hw * hk, r.front * hk, r.back * hk, 0.0f,
                                   r.dz * hk, 2.0f});
    }
    t.v_hint = glm::vec3(0, 0, 1);
    t.u_hint = glm::vec3(1, 0, 0);
    t.segments = segs * 4 / 3;
    t.spacing = 0.008f * hk;
    t.cap_start = 0.006f * hk;
    t.cap_end = 0.004f * hk;
    // Hair above a hairline that is high over the forehead and low at the nape.
    t.boundary = [=](float theta) {
      const float f = std::sin(theta);  // 1 front, -1 back
      return top * (f > 0.0f ? 0.30f + 0.34f * f * f : 0.30f + 0.42f * f);
    };
    t.material = [](const VertexInfo& v) { return v.beyond ? Material::hair : Material::skin; };
    tube(b, t);

    // Nose.
    {
      const float base_y = head.y + 0.22f * top;
      const glm::vec3 root(head.x, base_y, head.z + 0.026f * hk + 0.074f * hk);
      head_part({root, root + glm::vec3(0, -0.014f * hk, 0.016f * hk)},
                {{-0.010f * hk, 0.010f * hk, 0.010f * hk, 0.022f * hk, 0.008f * hk},
                 {0.006f * hk, 0.009f * hk, 0.009f * hk, 0.016f * hk, 0.009f * hk},
                 {0.016f * hk, 0.008f * hk, 0.008f * hk, 0.006f * hk, 0.008f * hk}},
                glm::vec3(1, 0, 0), 10, 0.006f * hk, 0.0f, 0.005f * hk, Material::skin);
    }
    // Eyes and brows (hair-coloured): the eyeline reads from a distance. Each eye is an almond
    // lying in the face's surface, its front 2 mm proud of it; each brow an arc above it. The face's
    // surface at (x, y) comes from the head's own sections.
    const std::vector<Section> head_secs = t.sections;
    auto face = [&, head_secs](float x, float y) {
      const Section sec = sample(head_secs, y - head.y);
      const float q = std::min(0.95f, std::abs(x) / sec.up);
      const float z = head.z + sec.dv + sec.vp * std::sqrt(1.0f - q * q);
      // the outward normal of the ellipse x^2/up^2 + (z - c)^2/vp^2 = 1 in the horizontal plane
      const glm::vec3 n = glm::normalize(
          glm::vec3(x / (sec.up * sec.up), 0.0f, (z - head.z - sec.dv) / (sec.vp * sec.vp)));
      return std::pair{glm::vec3(x, y, z), n};
    };
    const float eye_y = head.y + 0.295f * top;
    for (float side : {1.0f, -1.0f}) {
      {
        const auto [c, n] = face(side * 0.031f * hk, eye_y);
        const glm::vec3 along = glm::normalize(glm::cross(glm::vec3(0, 1, 0), n)) * side;
        const float half = 0.0135f * hk;
        const glm::vec3 centre = c - n * (0.0015f * hk);
        std::vector<Section> secs;
        for (int i = 0; i <= 6; ++i) {
          const float a = -1.0f + 2.0f * static_cast<float>(i) / 6.0f;
          const float r = std::sqrt(std::max(0.0f, 1.0f - a * a * 0.9f));
          secs.push_back(Section{half * (1.0f + a), 0.0040f * hk * r, 0.003f * hk * r,
                                 0.0065f * hk * r, 0.0055f * hk * r});
        }
        head_part({centre - along * half, centre + along * half}, std::move(secs), n, 12,
                  0.003f * hk, 0.002f * hk, 0.002f * hk, Material::hair);
      }
      {
        std::vector<glm::vec3> pts;
        const float xs[3] = {0.016f, 0.033f, 0.050f}, ys[3] = {0.0165f, 0.0205f, 0.0155f};
        glm::vec3 n_mid(0, 0, 1);
        for (int i = 0; i < 3; ++i) {
          const auto [c, n] = face(side * xs[i] * hk, eye_y + ys[i] * hk);
          pts.push_back(c + n * (0.0004f * hk));
          if (i == 1) n_mid = n;
        }
        const float L = glm::distance(pts[0], pts[1]) + glm::distance(pts[1], pts[2]);
        head_part(pts,
                  {{0.0f, 0.0015f * hk, 0.0012f * hk, 0.0026f * hk, 0.0026f * hk},
                   {0.3f * L, 0.0016f * hk, 0.0012f * hk, 0.0024f * hk, 0.0024f * hk},
                   {L, 0.0010f * hk, 0.0008f * hk, 0.0010f * hk, 0.0010f * hk}},
                  n_mid, 8, 0.004f * hk, 0.0012f * hk, 0.0008f * hk, Material::hair);
      }
    }
    // The mouth: two lips lying on the face's surface below the nose, the upper a flat bow, the
    // lower a little fuller, closed in a calm line (lip-coloured), so the face reads as a face.
    {
      const float mouth_y = head.y + 0.062f * top;
      const float half = 0.021f * hk;
      for (int lip = 0; lip < 2; ++lip) {
        const float dy = lip == 0 ? 0.0030f * hk : -0.0032f * hk;  // centre of each lip
        const float thick = lip == 0 ? 0.0028f * hk : 0.0038f * hk;
        std::vector<glm::vec3> pts;
        glm::vec3 n_mid(0, 0, 1);
        for (int i = 0; i <= 4; ++i) {
          const float a = -1.0f + 0.5f * static_cast<float>(i);  // -1 .. 1 across the mouth
          // the corners turn in and up a little; the lower lip's middle sags
          const float y = mouth_y + dy * (1.0f - 0.55f * a * a) + 0.0012f * hk * a * a;
          const auto [c, n] = face(a * half, y);
          pts.push_back(c - n * (0.0008f * hk));
          if (i == 2) n_mid = n;
        }
        float L = 0.0f;
        for (std::size_t i = 1; i < pts.size(); ++i) L += glm::distance(pts[i - 1], pts[i]);
        head_part(pts,
                  {{0.0f, 0.35f * thick, 0.35f * thick, 0.0012f * hk, 0.0012f * hk},
                   {0.5f * L, thick, thick, 0.0022f * hk, 0.0016f * hk},
                   {L, 0.35f * thick, 0.35f * thick, 0.0012f * hk, 0.0012f * hk}},
                  n_mid, 8, 0.003f * hk, 0.0008f * hk, 0.0008f * hk, Material::lips);
      }
    }
    // Classical bun high at the back of the head.
    if (opt.hair_bun) {
      const glm::vec3 centre = head + glm::vec3(0.0f, 0.62f * top, -0.090f * hk);
      const glm::vec3 axis = glm::normalize(glm::vec3(0.0f, 0.45f, -1.0f));
      const float r = 0.036f * hk;
      std::vector<Section> secs;
      for (int i = 0; i <= 6; ++i) {
        const float a = -1.0f + 2.0f * static_cast<float>(i) / 6.0f;
        const float rr = r * std::sqrt(std::max(0.0f, 1.0f - a * a * 0.92f)) * 1.1f;
        secs.push_back({r + a * r * 0.9f, rr, rr, rr, rr});
      }
      head_part({centre - axis * r, centre + axis * r}, std::move(secs), glm::vec3(1, 0, 0), segs,
                0.008f * hk, 0.1f * r, 0.1f * r, Material::hair);
    }
  }

  // A small part carried by the head (nose, eyes, brows, bun): a tube along `points` (v axis up,
  // u toward u_hint), weighted wholly to the head.
  void head_part(std::vector<glm::vec3> points, std::vector<Section> sections, glm::vec3 u_hint,
                 int segments, float spacing, float cap_start, float cap_end, Material m) {
    const std::size_t n = points.size();
    const Chain c = chain(std::move(points), std::vector<J>(n - 1, J::head), J::head, J::head,
                          std::vector<float>(n, 0.0f));
    TubeSpec t;
    t.chain = &c;
    t.sections = std::move(sections);
    t.v_hint = glm::vec3(0, 1, 0);
    t.u_hint = u_hint;
    t.segments = segments;
    t.spacing = spacing;
    t.cap_start = cap_start;
    t.cap_end = cap_end;
    t.material = constant(m);
    tube(b, t);
  }

  void arm(Side side) {
    const skeleton::ArmJoints a = skeleton::arm(side);
    // the shoulder's blend lies mostly inside the shoulder (the arm beyond the joint is nearly
    // rigid; its last 2.5 cm round the top of the shoulder in bras bas)
    Chain c = chain({at(a.upper), at(a.lower), at(a.hand)}, {a.upper, a.lower}, a.shoulder, a.hand,
                    {0.045f * k, 0.04f * k, 0.02f * k});
    c.shift = {-0.02f * k};
    const float L0 = c.s[1], L1 = c.s[2] - c.s[1];
    struct Row {
      int seg;
      float t, front, back, up, down, dv;
    };
    const Row rows[] = {
        // the top of the shoulder (up) stays under the trapezius line: the joint's centre is
        // about 3.5 cm under the acromion
        {0, -0.26f, 0.036f, 0.036f, 0.030f, 0.036f, -0.006f},
        {0, -0.12f, 0.043f, 0.043f, 0.034f, 0.042f, -0.004f},
        {0, 0.00f, 0.046f, 0.046f, 0.036f, 0.043f, -0.002f},
        {0, 0.12f, 0.045f, 0.045f, 0.038f, 0.041f, 0.000f},
        {0, 0.35f, 0.040f, 0.039f, 0.039f, 0.037f, 0.000f},
        {0, 0.60f, 0.037f, 0.035f, 0.034f, 0.033f, 0.000f},
        {0, 0.85f, 0.033f, 0.032f, 0.031f, 0.030f, 0.000f},
        {1, 0.00f, 0.031f, 0.031f, 0.030f, 0.029f, 0.000f},
        {1, 0.15f, 0.034f, 0.033f, 0.033f, 0.032f, 0.000f},
        {1, 0.40f, 0.031f, 0.030f, 0.028f, 0.028f, 0.000f},
        {1, 0.75f, 0.026f, 0.025f, 0.021f, 0.020f, 0.000f},
        {1, 1.00f, 0.026f, 0.026f, 0.016f, 0.016f, 0.000f},
        {1, 1.05f, 0.025f, 0.025f, 0.015f, 0.015f, 0.000f},
    };
    TubeSpec t;
    t.chain = &c;
    for (const Row& r : rows) {
      const float sx = r.seg == 0 ? r.t * L0 : L0 + r.t * L1;
      t.sections.push_back(
          Section{sx, r.front * k, r.back * k, r.up * k, r.down * k, 0.0f, r.dv * k, 2.0f});
    }
    t.v_hint = glm::vec3(0, 1, 0);
    t.u_hint = glm::vec3(0, 0, 1);
    t.segments = segs * 5 / 6;
    t.spacing = 0.015f * k;
    t.cap_start = 0.01f * k;
    t.cap_end = 0.006f * k;
    t.material = constant(Material::skin);
    tube(b, t);
  }

  void hand(Side side) {
    const bool left = side == Side::left;
    const J hand = skeleton::arm(side).hand;
    const J mid = left ? J::leftMiddleProximal : J::rightMiddleProximal;
    const J lower = skeleton::arm(side).lower;
    // Palm, wrist to knuckles.
    {
      const glm::vec3 w = at(hand);
      glm::vec3 m = at(mid);
      if (!s.present[index(mid)] || glm::distance(m, w) < 0.02f) {
        m = w + 0.5f * s.tip[index(left ? J::leftMiddleDistal : J::rightMiddleDistal)];
      }
      const Chain c = chain({w, m}, {hand}, lower, hand, {0.015f * k, 0.0f});
      const float L = c.length();
      TubeSpec t;
      t.chain = &c;
      t.sections = {
          {-0.08f * L, 0.026f * k, 0.026f * k, 0.016f * k, 0.016f * k, 0, 0, 2.4f},
          {0.0f, 0.028f * k, 0.028f * k, 0.017f * k, 0.017f * k, 0, 0, 2.6f},
          {0.3f * L, 0.036f * k, 0.035f * k, 0.016f * k, 0.015f * k, 0, -0.001f * k, 2.8f},
          {0.65f * L, 0.041f * k, 0.040f * k, 0.014f * k, 0.013f * k, 0, -0.002f * k, 2.8f},
          {0.92f * L, 0.041f * k, 0.040f * k, 0.012f * k, 0.011f * k, 0, -0.003f * k, 2.6f},
          {1.0f * L, 0.039f * k, 0.038f * k, 0.010f * k, 0.010f * k, 0, -0.003f * k, 2.4f},
      };
      t.v_hint = glm::vec3(0, 1, 0);
      t.u_hint = glm::vec3(0, 0, 1);
      t.segments = segs * 2 / 3;
      t.spacing = 0.008f * k;
      t.cap_start = 0.004f * k;
      t.cap_end = 0.006f * k;
      t.material = constant(Material::skin);
      tube(b, t);
    }
    // Fingers and thumb: one tube per finger through its three phalanges.
    const skeleton::FingerChains fingers = skeleton::finger_chains(side);
    const float radius[5] = {0.0125f, 0.0088f, 0.0091f, 0.0086f, 0.0076f};
    for (int f = 0; f < 5; ++f) {
      const auto& ph = fingers[f];
      if (!s.present[index(ph[0])] || !s.present[index(ph[1])] || !s.present[index(ph[2])]) {
        continue;
      }
      const glm::vec3 end = tip(ph[2]);
      if (glm::distance(end, at(ph[2])) < 1e-3f) continue;
      const float bl = 0.006f * k;
      const Chain c = chain({at(ph[0]), at(ph[1]), at(ph[2]), end}, {ph[0], ph[1], ph[2]}, hand,
                            ph[2], {f == 0 ? 0.008f * k : bl, bl, bl, 0.0f});
      const float r = radius[f] * k;
      const float L = c.length();
      TubeSpec t;
      t.chain = &c;
      if (f == 0) {
        // Thumb: the metacarpal is the fleshy thenar, flattened against the palm.
        t.sections = {
            {-0.006f * k, 1.05f * r, 1.05f * r, 0.85f * r, 0.85f * r},
            {0.45f * c.s[1], 1.25f * r, 1.15f * r, 0.9f * r, 0.9f * r},
            {c.s[1], 0.95f * r, 0.95f * r, 0.8f * r, 0.8f * r},
            {0.5f * (c.s[1] + c.s[2]), 0.85f * r, 0.85f * r, 0.72f * r, 0.72f * r},
            {c.s[2], 0.8f * r, 0.8f * r, 0.68f * r, 0.68f * r},
            {0.5f * (c.s[2] + L), 0.76f * r, 0.76f * r, 0.62f * r, 0.62f * r},
            {L - 0.6f * r, 0.66f * r, 0.66f * r, 0.52f * r, 0.52f * r},
        };
      } else {
        t.sections = {
            {-0.014f * k, 1.05f * r, 1.05f * r, 0.9f * r, 0.9f * r},
            {0.0f, r, r, 0.88f * r, 0.88f * r},
            {0.5f * c.s[1], 0.94f * r, 0.94f * r, 0.82f * r, 0.82f * r},
            {c.s[1], 0.9f * r, 0.9f * r, 0.8f * r, 0.8f * r},
            {0.5f * (c.s[1] + c.s[2]), 0.84f * r, 0.84f * r, 0.74f * r, 0.74f * r},
            {c.s[2], 0.8f * r, 0.8f * r, 0.7f * r, 0.7f * r},
            {0.5f * (c.s[2] + L), 0.76f * r, 0.76f * r, 0.66f * r, 0.66f * r},
            {L - 0.7f * r, 0.7f * r, 0.7f * r, 0.6f * r, 0.6f * r},
        };
      }
      t.v_hint = glm::vec3(0, 1, 0);
      t.u_hint = glm::vec3(0, 0, 1);
      t.segments = std::max(8, segs / 3);
      t.spacing = 0.0055f * k;
      t.cap_start = 0.3f * r;
      t.cap_end = 0.65f * r;
      t.material = constant(Material::skin);
      tube(b, t);
    }
  }

  void leg(Side side) {
    const skeleton::LegJoints l = skeleton::leg(side);
    const bool left = side == Side::left;
    // the hip's blend lies inside the pelvis (the thigh below the joint is rigid)
    Chain c = chain({at(l.upper), at(l.lower), at(l.foot)}, {l.upper, l.lower}, J::hips, l.foot,
                    {0.04f * k, 0.05f * k, 0.025f * k});
    c.shift = {-0.04f * k};
    const float L0 = c.s[1], L1 = c.s[2] - c.s[1];
    struct Row {
      int seg;
      float t, outer, inner, front, back, du, dz;
    };
    const Row rows[] = {
        // the top of the thigh stays inside the pelvis, and leaves it below the hip joint
        {0, -0.15f, 0.045f, 0.055f, 0.048f, 0.060f, 0.000f, -0.006f},
        {0, -0.05f, 0.058f, 0.068f, 0.058f, 0.072f, 0.002f, -0.006f},
        {0, 0.06f, 0.072f, 0.076f, 0.066f, 0.078f, 0.006f, -0.003f},
        {0, 0.25f, 0.076f, 0.071f, 0.069f, 0.071f, 0.007f, 0.000f},
        {0, 0.50f, 0.067f, 0.063f, 0.062f, 0.061f, 0.004f, 0.000f},
        {0, 0.75f, 0.056f, 0.054f, 0.054f, 0.052f, 0.002f, 0.000f},
        {0, 0.92f, 0.048f, 0.047f, 0.049f, 0.045f, 0.000f, 0.000f},
        {1, 0.00f, 0.046f, 0.045f, 0.050f, 0.043f, 0.000f, 0.000f},
        {1, 0.10f, 0.043f, 0.042f, 0.044f, 0.046f, 0.000f, 0.000f},
        {1, 0.28f, 0.046f, 0.044f, 0.040f, 0.058f, 0.000f, 0.000f},
        {1, 0.45f, 0.042f, 0.040f, 0.037f, 0.052f, 0.000f, 0.000f},
        {1, 0.70f, 0.032f, 0.031f, 0.030f, 0.034f, 0.000f, 0.000f},
        {1, 0.88f, 0.026f, 0.026f, 0.026f, 0.028f, 0.000f, 0.000f},
        {1, 1.00f, 0.028f, 0.028f, 0.030f, 0.030f, 0.000f, 0.000f},
        {1, 1.07f, 0.027f, 0.027f, 0.028f, 0.028f, 0.000f, 0.000f},
    };
    TubeSpec t;
    t.chain = &c;
    for (const Row& r : rows) {
      const float sx = r.seg == 0 ? r.t * L0 : L0 + r.t * L1;
      t.sections.push_back(
          Section{sx, r.outer * k, r.inner * k, r.front * k, r.back * k, r.du * k, r.dz * k, 2.0f});
    }
    t.v_hint = glm::vec3(0, 0, 1);
    t.u_hint = glm::vec3(left ? 1.0f : -1.0f, 0, 0);
    t.segments = segs;
    t.spacing = 0.017f * k;
    t.cap_start = 0.01f * k;
    t.cap_end = 0.006f * k;
    // The leotard's leg line is cut on the thigh, so that it moves with the thigh: above it the
    // top of the leg is leotard (where it meets the pelvis, and wherever the raised thigh shows
    // its top). Arc length below the hip joint per direction: level with the hip joint outside,
    // through the fold of the groin in front, under the buttock behind, and short inside, where
    // the pelvis carries the crotch (a raised thigh takes no flap of leotard with it).
    const float kk = k;
    t.boundary = [=](float theta) {
      const float c = std::cos(theta), f = std::sin(theta);
      const float outer = c > 0.0f ? c * c : 0.0f, inner = c < 0.0f ? c * c : 0.0f;
      const float front = f > 0.0f ? f * f : 0.0f, back = f < 0.0f ? f * f : 0.0f;
      return (0.010f * outer + 0.040f * front + 0.035f * inner + 0.060f * back) * kk;
    };
    t.material = [](const VertexInfo& v) { return v.beyond ? Material::tights : Material::leotard; };
    tube(b, t);
  }

  void foot(Side side) {
    const skeleton::LegJoints l = skeleton::leg(side);
    const bool left = side == Side::left;
    const glm::vec3 ankle = at(l.foot);
    const glm::vec3 heel = ankle + (left ? s.left_heel : s.right_heel);
    glm::vec3 ball = at(l.toes);
    glm::vec3 toe_tip = tip(l.toes);
    if (!s.present[index(l.toes)]) ball = ankle + 0.71f * (toe_tip - ankle);
    const float floor_y = heel.y;
    const float ah = ankle.y - floor_y;  // ankle height
    const float hy = ah / 0.07f;         // height scale
    const float axis_y = floor_y + 0.035f * hy;
    auto flat = [&](glm::vec3 p) { return glm::vec3(p.x, axis_y, p.z); };
    const glm::vec3 a = flat(ankle), bl = flat(ball), tt = flat(toe_tip);
    const float heel_len =
        std::max(0.02f, glm::dot(flat(ankle) - flat(heel), glm::normalize(bl - a)));
    const Chain c = chain({a, bl, tt}, {l.foot, l.toes}, l.foot, l.toes, {0.0f, 0.014f * k, 0.0f});
    const float ball_len = c.s[1], toe_len = c.s[2] - c.s[1];
    // Position along the foot in the default dancer's units -> this foot's arc length.
    auto s_of = [&](float z) {
      if (z < 0.0f) return z / 0.05f * heel_len;
      if (z < 0.135f) return z / 0.135f * ball_len;
      return ball_len + (z - 0.135f) / 0.055f * toe_len;
    };
    struct Row {
      float z, lo, hi, outer, inner, du, e;
    };
    const Row rows[] = {
        {-0.052f, 0.012f, 0.052f, 0.020f, 0.020f, 0.000f, 2.2f},
        {-0.045f, 0.003f, 0.072f, 0.027f, 0.027f, 0.000f, 2.4f},
        {-0.028f, 0.000f, 0.090f, 0.030f, 0.030f, 0.000f, 2.6f},
        {0.000f, 0.000f, 0.098f, 0.031f, 0.032f, 0.000f, 2.6f},
        {0.035f, 0.000f, 0.086f, 0.034f, 0.036f, 0.000f, 2.6f},
        {0.075f, 0.000f, 0.064f, 0.037f, 0.040f, 0.000f, 2.6f},
        {0.110f, 0.000f, 0.048f, 0.039f, 0.043f, -0.001f, 2.6f},
        {0.135f, 0.000f, 0.041f, 0.039f, 0.043f, -0.002f, 2.6f},
        {0.155f, 0.001f, 0.035f, 0.033f, 0.039f, -0.004f, 2.5f},
        {0.170f, 0.002f, 0.031f, 0.027f, 0.033f, -0.006f, 2.4f},
        {0.182f, 0.004f, 0.027f, 0.020f, 0.025f, -0.007f, 2.3f},
        {0.188f, 0.006f, 0.024f, 0.013f, 0.016f, -0.007f, 2.2f},
    };
    TubeSpec t;
    t.chain = &c;
    for (const Row& r : rows) {
      const float lo = r.lo * hy, hi = r.hi * hy;
      const float centre = 0.5f * (lo + hi);
      const float half = 0.5f * (hi - lo);
      t.sections.push_back(Section{s_of(r.z), r.outer * k, r.inner * k, half, half, r.du * k,
                                   floor_y + centre - axis_y, r.e});
    }
    t.v_hint = glm::vec3(0, 1, 0);
    t.u_hint = glm::vec3(left ? 1.0f : -1.0f, 0, 0);
    t.segments = segs * 5 / 6;
    t.spacing = 0.008f * k;
    t.cap_start = 0.004f * k;
    t.cap_end = 0.004f * k;
    const float kk = k;
    // Pointe shoe: satin over the toes, the sole and the sides; tights over the instep, up to a
    // vamp line that runs back from the top of the foot toward the ankle bones.
    auto upper = [](float theta) { return std::sin(theta) > 0.35f; };
    t.boundary = [=](float theta) {
      if (!upper(theta)) return std::numeric_limits<float>::quiet_NaN();
      return s_of(0.078f - 0.065f * (1.0f - std::sin(theta)) / 0.65f);
    };
    t.material = [=](const VertexInfo& v) {
      return upper(v.theta) && !v.beyond ? Material::tights : Material::shoes;
    };
    (void)kk;
    tube(b, t);
  }

  // Places every part's rectangle (its perimeter x its length, caps included, at one scale for
  // all parts, so a texture has the same density everywhere) in the unit square by shelf
  // packing, tallest first, with a gap of kAtlasGap between rectangles, and maps the part-local
  // coordinates into it (v grows from the part's start to its end).
  void atlas(Mesh& m) const {
    const std::size_t n = b.part_size.size();
    float area = 0.0f, widest = 0.0f;
    for (glm::vec2 sz : b.part_size) {
      area += sz.x * sz.y;
      widest = std::max(widest, sz.x);
    }
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) {
      return b.part_size[a].y > b.part_size[c].y;
    });
    // Shelves of width `row`, in metres; scaled to the unit square afterwards. The gap is
    // given in metres, from the side of a first packing without gaps (1.5 x kAtlasGap of it,
    // which stays at least kAtlasGap of the final side).
    auto pack = [&](float row, float gap, std::vector<glm::vec2>& origin) {
      float x = gap, y = gap, shelf = 0.0f, used_w = 0.0f;
      origin.assign(n, glm::vec2(0.0f));
      for (std::size_t i : order) {
        const glm::vec2 sz = b.part_size[i];
        if (x > gap && x + sz.x + gap > row) {
          x = gap;
          y += shelf + gap;
          shelf = 0.0f;
        }
        origin[i] = glm::vec2(x, y);
        x += sz.x + gap;
        used_w = std::max(used_w, x);
        shelf = std::max(shelf, sz.y);
      }
      return std::max(used_w, y + shelf + gap);  // side of the square that holds it all
    };
    std::vector<glm::vec2> origin;
    const float row = std::max(widest, std::sqrt(area) * 1.15f);
    const float first = pack(row, 0.0f, origin);
    const float side = pack(row, first * kAtlasGap * 1.5f, origin);
    const float scale = 1.0f / side;
    m.uvs.resize(m.positions.size());
    m.parts.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t lo = b.part_first[i];
      const std::uint32_t hi = i + 1 < n ? b.part_first[i + 1]
                                         : static_cast<std::uint32_t>(m.positions.size());
      const glm::vec2 sz = b.part_size[i];
      // the poles lie just beyond the rings: keep them inside the rectangle
      float vmin = 0.0f, vmax = sz.y;
      for (std::uint32_t v = lo; v < hi; ++v) {
        vmin = std::min(vmin, b.local_uv[v].y);
        vmax = std::max(vmax, b.local_uv[v].y);
      }
      const float len = vmax - vmin;
      for (std::uint32_t v = lo; v < hi; ++v) {
        const glm::vec2 l = b.local_uv[v];
        const float along = len > 0.0f ? (l.y - vmin) / len * sz.y : 0.0f;
        m.uvs[v] = (origin[i] + glm::vec2(l.x * sz.x, along)) * scale;
      }
      m.parts.push_back({lo, hi - lo, origin[i] * scale, (origin[i] + sz) * scale});
    }
  }

  Mesh finish() {
    Mesh& m = b.mesh;
    // Normals: area-weighted face normals, per part (parts share no vertices).
    m.normals.assign(m.positions.size(), glm::vec3(0.0f));
    for (const auto& tris : m.triangles) {
      for (std::size_t i = 0; i + 2 < tris.size(); i += 3) {
        const glm::vec3& p0 = m.positions[tris[i]];
        const glm::vec3 n =
            glm::cross(m.positions[tris[i + 1]] - p0, m.positions[tris[i + 2]] - p0);
        for (int c = 0; c < 3; ++c) m.normals[tris[i + c]] += n;
      }
    }
    for (auto [a, c] : b.seams) m.normals[a] = m.normals[c] = m.normals[a] + m.normals[c];
    for (auto& n : m.normals) {
      const float len = glm::length(n);
      n = len > 1e-12f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    atlas(m);
    // Weights: the four largest, normalized so that they sum to exactly 1 in float.
    m.joints.resize(b.w.size());
    m.weights.resize(b.w.size());
    for (std::size_t v = 0; v < b.w.size(); ++v) {
      Weights w = b.w[v];
      std::array<int, 8> order{0, 1, 2, 3, 4, 5, 6, 7};
      for (int i = 1; i < w.n; ++i) {  // insertion sort, largest weight first
        for (int q = i; q > 0 && w.w[order[q]] > w.w[order[q - 1]]; --q) {
          std::swap(order[q], order[q - 1]);
        }
      }
      const int n = std::min(4, w.n);
      float total = 0.0f;
      for (int i = 0; i < n; ++i) total += w.w[order[i]];
      std::array<std::uint8_t, 4> js{0, 0, 0, 0};
      glm::vec4 ws(0.0f);
      float sum = 0.0f;
      for (int i = 0; i < n; ++i) {
        js[i] = static_cast<std::uint8_t>(w.j[order[i]]);
        ws[i] = i + 1 < n ? w.w[order[i]] / total : 1.0f - sum;
        sum += ws[i];
      }
      m.joints[v] = js;
      m.weights[v] = ws;
    }
    return std::move(b.mesh);
  }
};

// ---- glTF ---------------------------------------------------------------------------------------

int add_view(tinygltf::Model& model, const void* data, std::size_t bytes, int target) {
  auto& buf = model.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView bv;
  bv.buffer = 0;
  bv.byteOffset = buf.size();
  bv.byteLength = bytes;
  if (target) bv.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model.bufferViews.push_back(bv);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, std::size_t count,
                 bool normalized = false) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

int material(tinygltf::Model& model, const std::string& name, glm::vec3 rgb, float roughness,
             float metallic = 0.0f) {
  tinygltf::Material m;
  m.name = name;
  m.pbrMetallicRoughness.baseColorFactor = {rgb.r, rgb.g, rgb.b, 1.0};
  m.pbrMetallicRoughness.metallicFactor = metallic;
  m.pbrMetallicRoughness.roughnessFactor = roughness;
  m.pbrMetallicRoughness.baseColorTexture.index = 0;  // the costume texture, TEXCOORD_0
  model.materials.push_back(m);
  return static_cast<int>(model.materials.size()) - 1;
}

}  // namespace

std::size_t Mesh::triangle_count() const {
  std::size_t n = 0;
  for (const auto& t : triangles) n += t.size() / 3;
  return n;
}

Mesh build_mesh(const skeleton::Skeleton& s, const AvatarOptions& options) {
  Body body{s, skeleton::rest_positions(s), 1.0f, std::clamp(options.segments, 12, 48), options,
            {}};
  const float height = skeleton::measure(s).height;
  body.k = height > 0.5f ? height / 1.68f : 1.0f;
  body.torso();
  body.neck_and_head();
  for (Side side : {Side::left, Side::right}) {
    body.arm(side);
    body.hand(side);
    body.leg(side);
    body.foot(side);
  }
  return body.finish();
}

tinygltf::Model build_model(const skeleton::Skeleton& s, const AvatarOptions& options) {
  const Mesh mesh = build_mesh(s, options);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Arabesque avatar generator";
  model.buffers.resize(1);

  // Joint nodes, in JointId order.
  const auto rest = skeleton::rest_positions(s);
  tinygltf::Value::Object bones;
  for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
    const auto j = static_cast<J>(i);
    tinygltf::Node n;
    n.name = std::string(skeleton::name(j));
    const glm::vec3 o = s.offset[i];
    n.translation = {o.x, o.y, o.z};
    model.nodes.push_back(n);
    const std::int8_t p = skeleton::parent(j);
    if (p != skeleton::kNoParent)
      model.nodes[static_cast<std::size_t>(p)].children.push_back(static_cast<int>(i));
    tinygltf::Value::Object bone;
    bone["node"] = tinygltf::Value(static_cast<int>(i));
    bones[n.name] = tinygltf::Value(bone);
  }

  // Vertex data.
  const std::size_t nv = mesh.positions.size();
  std::vector<float> pos, nrm, wts, uv;
  pos.reserve(nv * 3);
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (std::size_t v = 0; v < nv; ++v) {
    const glm::vec3 p = mesh.positions[v];
    pos.insert(pos.end(), {p.x, p.y, p.z});
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    const glm::vec3 n = mesh.normals[v];
    nrm.insert(nrm.end(), {n.x, n.y, n.z});
    const glm::vec4 w = mesh.weights[v];
    wts.insert(wts.end(), {w.x, w.y, w.z, w.w});
    uv.insert(uv.end(), {mesh.uvs[v].x, mesh.uvs[v].y});
  }
  std::vector<std::uint8_t> jts;
  jts.reserve(nv * 4);
  for (const auto& j : mesh.joints) jts.insert(jts.end(), j.begin(), j.end());

  const int pos_acc =
      add_accessor(model, add_view(model, pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
  model.accessors[pos_acc].minValues = {lo.x, lo.y, lo.z};
  model.accessors[pos_acc].maxValues = {hi.x, hi.y, hi.z};
  const int nrm_acc =
      add_accessor(model, add_view(model, nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
  const int uv_acc =
      add_accessor(model, add_view(model, uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
  const int jts_acc =
      add_accessor(model, add_view(model, jts.data(), jts.size(), TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, nv);
  const int wts_acc =
      add_accessor(model, add_view(model, wts.data(), wts.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, nv);

  // The costume texture: one white texel, so every material looks as its colour says until a
  // costume's image replaces images[0] (laid out as Mesh::parts).
  static constexpr std::uint8_t kWhitePng[] = {
      0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48,
      0x44, 0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x02, 0x00, 0x00,
      0x00, 0x90, 0x77, 0x53, 0xDE, 0x00, 0x00, 0x00, 0x0C, 0x49, 0x44, 0x41, 0x54, 0x78,
      0x9C, 0x63, 0xF8, 0xFF, 0xFF, 0x3F, 0x00, 0x05, 0xFE, 0x02, 0xFE, 0x0D, 0xEF, 0x46,
      0xB8, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4E, 0x44, 0xAE, 0x42, 0x60, 0x82};
  tinygltf::Image costume;
  costume.name = "costume";
  costume.mimeType = "image/png";
  costume.bufferView = add_view(model, kWhitePng, sizeof kWhitePng, 0);
  model.images.push_back(costume);
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  model.samplers.push_back(sampler);
  tinygltf::Texture texture;
  texture.name = "costume";
  texture.source = 0;
  texture.sampler = 0;
  model.textures.push_back(texture);

  const std::array<int, kMaterialCount> mats = {
      material(model, "skin", options.skin, 0.55f),
      material(model, "leotard", options.leotard, 0.6f),
      material(model, "tights", options.tights, 0.5f),
      material(model, "pointe shoes", options.shoes, 0.32f),
      material(model, "hair", options.hair, 0.45f),
      material(model, "lips", options.lips, 0.4f),
  };

  tinygltf::Mesh gm;
  gm.name = "dancer";
  const bool wide = nv > 65535;
  for (std::size_t m = 0; m < kMaterialCount; ++m) {
    const auto& tris = mesh.triangles[m];
    if (tris.empty()) continue;
    int view;
    if (wide) {
      view = add_view(model, tris.data(), tris.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      std::vector<std::uint16_t> idx(tris.begin(), tris.end());
      view = add_view(model, idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    tinygltf::Primitive prim;
    prim.indices = add_accessor(
        model, view,
        wide ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
        TINYGLTF_TYPE_SCALAR, tris.size());
    prim.attributes["POSITION"] = pos_acc;
    prim.attributes["NORMAL"] = nrm_acc;
    prim.attributes["TEXCOORD_0"] = uv_acc;
    prim.attributes["JOINTS_0"] = jts_acc;
    prim.attributes["WEIGHTS_0"] = wts_acc;
    prim.material = mats[m];
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    gm.primitives.push_back(prim);
  }
  model.meshes.push_back(gm);

  // Skin: inverse bind matrices are translations by -rest (the bind pose has no rotation).
  std::vector<float> ibm;
  tinygltf::Skin skin;
  skin.name = "dancer";
  for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
    skin.joints.push_back(static_cast<int>(i));
    const glm::vec3 r = rest[i];
    const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -r.x, -r.y, -r.z, 1};
    ibm.insert(ibm.end(), m, m + 16);
  }
  skin.skeleton = 0;
  skin.inverseBindMatrices =
      add_accessor(model, add_view(model, ibm.data(), ibm.size() * 4, 0),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, skeleton::kJointCount);
  model.skins.push_back(skin);

  tinygltf::Node mesh_node;
  mesh_node.name = "dancer";
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  model.nodes.push_back(mesh_node);

  tinygltf::Scene scene;
  scene.name = options.name;
  scene.nodes = {0, kMeshNode};
  tinygltf::Value::Object humanoid;
  humanoid["humanBones"] = tinygltf::Value(bones);
  tinygltf::Value::Object extras;
  extras["humanoid"] = tinygltf::Value(humanoid);
  scene.extras = tinygltf::Value(extras);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  return model;
}

int append_accessor(tinygltf::Model& model, std::span<const float> values, int type, bool min_max) {
  if (model.buffers.empty()) model.buffers.resize(1);
  const int comps = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(type));
  const std::size_t count = comps > 0 ? values.size() / static_cast<std::size_t>(comps) : 0;
  const int acc = add_accessor(model, add_view(model, values.data(), values.size() * 4, 0),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, type, count);
  if (min_max && count > 0) {
    std::vector<double> lo(comps, 1e300), hi(comps, -1e300);
    for (std::size_t e = 0; e < count; ++e) {
      for (int c = 0; c < comps; ++c) {
        const double v = values[e * comps + c];
        lo[c] = std::min(lo[c], v);
        hi[c] = std::max(hi[c], v);
      }
    }
    model.accessors[acc].minValues = lo;
    model.accessors[acc].maxValues = hi;
  }
  return acc;
}

std::vector<std::uint8_t> write_glb(const tinygltf::Model& model) {
  tinygltf::TinyGLTF io;
  std::ostringstream out;
  // a stream that failed part-way (out of memory) holds a truncated file: never return it
  if (!io.WriteGltfSceneToStream(&model, out, false, true) || !out) return {};
  const std::string bytes = out.str();
  return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
}

std::vector<std::uint8_t> build_glb(const skeleton::Skeleton& s, const AvatarOptions& options) {
  return write_glb(build_model(s, options));
}

}  // namespace engine::avatar
