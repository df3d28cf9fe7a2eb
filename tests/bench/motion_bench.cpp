// Motion runtime costs (engine/motion/motion.hpp): sampling one dancer's full pose (51 joints,
// fingers included; target at most 1 µs) and compiling a generated 10,000-frame score (target
// under 100 ms; the score text is generated and parsed outside the timed loop).
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <string>

#include "engine/motion/motion.hpp"
#include "engine/score/parser.hpp"

namespace {

using namespace engine;

// An exercise of `frames` key poses, four per 4/4 bar: port de bras through the named arm
// positions over feet in fifth, relevés, pliés, a pirouette, a tendu, a via path, with efforts
// that change every bar. Poses repeat every 16 frames, as exercises do.
std::string make_score(std::size_t frames) {
  static const char* const arms[] = {"fifth-en-bas",  "fifth-en-avant",       "second",
                                     "fifth-en-haut", "fourth-en-haut right", "third left",
                                     "demi-seconde",  "first-arabesque right"};
  std::string s = "bmn 1\ntitle \"Benchmark\"\nstyle cecchetti\ntempo 96 bpm\nmeter 4/4\n\n";
  for (std::size_t f = 0; f < frames; ++f) {
    if (f % 4 == 0) s += "bar " + std::to_string(f / 4 + 1) + "\n";
    s += "frame at " + std::to_string(f % 4 + 1) + "\n";
    s += std::string("  arms ") + arms[f % 8] + "\n";
    switch (f % 16) {
      case 0:
        s += "  feet fifth right\n  head square\n";
        break;
      case 3:
        s += "  plie demi\n  head turn left 0.4, tilt left 0.3\n";
        break;
      case 5:
        s += "  releve demi\n";
        break;
      case 6:
        s += "  right-foot 1 0.1 level support demi-pointe\n  left-foot 2.5 0.3 front\n"
             "  turn 1 right\n";
        break;
      case 7:
        s += "  feet fifth left\n  path right-hand via 4 0.9 front\n";
        break;
      case 9:
        s += "  right-foot 1 0.4 front touch\n  left-foot 1 0 level support\n";
        break;
      case 10:
        s += "  feet fifth right\n  body bend back 0.3\n";
        break;
      case 12:
        s += "  feet first\n  plie demi\n";
        break;
      case 13:
        s += "  elevation 20\n";
        break;
      case 14:
        s += "  plie demi\n  feet fifth right\n";
        break;
      default:
        break;
    }
    if (f % 4 == 0) {
      const int k = static_cast<int>(f / 4 % 5) - 2;
      s += "  effort time " + std::to_string(0.4 * k) + " weight " + std::to_string(-0.3 * k) +
           " space " + std::to_string(0.45 * k) + "\n";
    }
  }
  return s;
}

const score::Score& bench_score() {
  static const score::Score s = [] {
    auto r = score::parse(make_score(score::kMaxFrames), "bench.bmn");
    if (!r.ok()) return score::Score{};
    return *r.score;
  }();
  return s;
}

const rules::Solver& bench_solver() {
  static const rules::Solver solver(skeleton::default_dancer(), skeleton::Profile::ballet,
                                    rules::settings_for(bench_score()));
  return solver;
}

void BM_CompileScore(benchmark::State& state) {
  const score::Score& s = bench_score();
  if (s.frames.size() != score::kMaxFrames) {
    state.SkipWithError("the generated score did not parse");
    return;
  }
  for (auto _ : state) {
    motion::Motion m = motion::Motion::compile(s, bench_solver());
    benchmark::DoNotOptimize(m);
  }
  state.counters["frames"] = static_cast<double>(s.frames.size());
}
BENCHMARK(BM_CompileScore)->Unit(benchmark::kMillisecond);

// One dancer's full pose at times spread over the score (a different transition each call).
void BM_SamplePose(benchmark::State& state) {
  static const motion::Motion m = motion::Motion::compile(bench_score(), bench_solver());
  std::array<glm::quat, skeleton::kJointCount> local{};
  glm::vec3 root{0.0f};
  const motion::EffortOverride none;
  const double step = 0.0137;  // seconds: never on a key
  double t = 0.0;
  for (auto _ : state) {
    m.sample(0, t, none, local, root);
    benchmark::DoNotOptimize(local.data());
    benchmark::DoNotOptimize(root);
    benchmark::ClobberMemory();
    t += step;
    if (t > m.duration()) t = 0.0;
  }
}
BENCHMARK(BM_SamplePose);

// The same with a playback effort override (the per-sample effort blend is not precomputed).
void BM_SamplePoseOverride(benchmark::State& state) {
  static const motion::Motion m = motion::Motion::compile(bench_score(), bench_solver());
  std::array<glm::quat, skeleton::kJointCount> local{};
  glm::vec3 root{0.0f};
  motion::EffortOverride o;
  o.time = 0.7f;
  o.space = -0.8f;
  o.weight = 0.5f;
  const double step = 0.0137;
  double t = 0.0;
  for (auto _ : state) {
    m.sample(0, t, o, local, root);
    benchmark::DoNotOptimize(local.data());
    benchmark::DoNotOptimize(root);
    benchmark::ClobberMemory();
    t += step;
    if (t > m.duration()) t = 0.0;
  }
}
BENCHMARK(BM_SamplePoseOverride);

}  // namespace

BENCHMARK_MAIN();
