// The service's per-tick work for one frame (server/rooms/room.cpp): sample every streamed
// dancer's pose from the compiled motion and encode the binary frame once (it is then shared by
// every socket of the room). Rooms of 1 and of 8 dancers; the counter ns_per_dancer_frame is
// the cost of one dancer in one frame. The score is tests/load/scores/ensemble-8.bmn, the one
// the capacity run streams for rooms of eight.
#include <benchmark/benchmark.h>

#include <array>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/motion/motion.hpp"
#include "engine/score/parser.hpp"
#include "proto/frame.hpp"

#ifndef ARABESQUE_SOURCE_DIR
#define ARABESQUE_SOURCE_DIR "."
#endif

namespace {

using namespace engine;

const score::Score* ensemble() {
  static const std::optional<score::Score> s = []() -> std::optional<score::Score> {
    std::ifstream in(ARABESQUE_SOURCE_DIR "/tests/load/scores/ensemble-8.bmn");
    std::stringstream text;
    text << in.rdbuf();
    auto r = score::parse(text.str(), "ensemble-8.bmn");
    if (!r.ok()) return std::nullopt;
    return *r.score;
  }();
  return s ? &*s : nullptr;
}

void BM_SampleEncode(benchmark::State& state) {
  const score::Score* s = ensemble();
  if (!s) {
    state.SkipWithError("tests/load/scores/ensemble-8.bmn did not parse");
    return;
  }
  static const rules::Solver solver(skeleton::default_dancer(), skeleton::Profile::ballet,
                                    rules::settings_for(*s));
  static const motion::Motion m = motion::Motion::compile(*s, solver);
  const auto dancers = static_cast<std::size_t>(state.range(0));
  std::vector<std::array<proto::Quat, skeleton::kJointCount>> rotations(dancers);
  std::vector<proto::DancerPose> poses(dancers);
  std::array<glm::quat, skeleton::kJointCount> local{};
  std::vector<std::uint8_t> out(proto::frame_size(dancers, skeleton::kJointCount));
  const motion::EffortOverride none;
  double t = 0.0;
  std::uint32_t index = 0;
  for (auto _ : state) {
    for (std::size_t d = 0; d < dancers; ++d) {
      glm::vec3 root{0.0f};
      m.sample(d, t, none, local, root);
      for (std::size_t j = 0; j < skeleton::kJointCount; ++j)
        rotations[d][j] = {local[j].x, local[j].y, local[j].z, local[j].w};
      poses[d] = {static_cast<std::uint8_t>(d), {root.x, root.y, root.z}, rotations[d]};
    }
    const proto::FrameHeader h{proto::kFlagPlaying, index++, t, 1718000000123456ull};
    const auto r = proto::encode_frame(h, skeleton::kJointCount, poses, out);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(out.data());
    t += 1.0 / 60.0;
    if (t > m.duration()) t = 0.0;
  }
  state.counters["frame_bytes"] = static_cast<double>(out.size());
  state.counters["ns_per_dancer_frame"] = benchmark::Counter(
      static_cast<double>(state.iterations() * dancers) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleEncode)->Arg(1)->Arg(8);

}  // namespace

BENCHMARK_MAIN();
