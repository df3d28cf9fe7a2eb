// A jump's timing: the flight follows gravity from the root's rise (the floor key's height with
// its legs straight to the airborne key's), a demi-plié before take-off and after landing.
#include <algorithm>
#include <cmath>

#include "engine/motion/build.hpp"

namespace engine::motion::detail {

using Jump = TransitionInfo::Jump;
using Amounts = Motion::Amounts;

std::optional<float> plan_jump(Segment& g, TransitionInfo& ti, const Key& ka, const Key& kb,
                               const rules::PoseSpec& floor_spec, SolveCache& cache) {
  const double T = g.t1 - g.t0;
  const float y_apex = g.jump == Jump::take_off ? kb.pose.root.y : ka.pose.root.y;
  const float y_floor = g.jump == Jump::take_off ? ka.pose.root.y : kb.pose.root.y;
  // the legs leave and meet the floor straight: the floor key's height without its plié
  g.y_ground = y_floor;
  if (floor_spec.plie) {
    rules::PoseSpec straight = floor_spec;
    straight.plie.reset();
    rules::KeyPose sp;
    cache.solve(straight, sp);
    g.y_ground = std::max(y_floor, sp.root.y);
  }
  const float H = y_apex - g.y_ground;
  if (H < kMinJumpRise || T <= 0.0) {
    g.jump = Jump::none;
    return std::nullopt;
  }
  std::optional<float> refit;
  float gr = Amounts::gravity;
  double tf = std::sqrt(2.0 * H / gr);
  if (tf > 0.75 * T) {
    tf = 0.7 * T;
    gr = static_cast<float>(2.0 * H / (tf * tf));
    refit = gr;
  }
  g.gravity = gr;
  g.v0 = static_cast<float>(gr * tf);
  const double tp = std::min(27.0 * Amounts::jump_plie_m / (4.0 * g.v0), T - tf);
  if (g.jump == Jump::take_off) {
    g.y_from = y_floor;
    g.flight0 = g.t1 - tf;
    g.hold_end = g.flight0 - tp;
    g.w0 = g.flight0;
    g.w1 = g.t1;
    ti.take_off_time = g.flight0;
  } else {
    g.y_from = y_apex;
    g.y_to = y_floor;
    g.flight1 = g.t0 + tf;
    g.hold_end = g.flight1 + tp;
    g.w0 = g.t0;
    g.w1 = g.flight1;
    ti.take_off_time = g.flight1;
  }
  ti.jump = g.jump;
  ti.gravity = gr;
  return refit;
}

}  // namespace engine::motion::detail
