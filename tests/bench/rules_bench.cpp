// Solving key poses (engine/rules/solver.hpp). Target from the engine issue: one full key pose
// (51 joints, fingers included, with the floor, limit and legs checks) in under 5 µs.
#include <benchmark/benchmark.h>

#include "engine/rules/solver.hpp"
#include "engine/score/parser.hpp"

namespace {

using namespace engine;

// The specs of a small class: fifth and port de bras, a tendu, an arabesque, a plié, a relevé.
std::vector<rules::PoseSpec> specs() {
  const char* text =
      "bmn 1\nbar 1\nframe at 1\n  feet fifth right\n  arms fifth-en-bas\n"
      "frame at 2\n  arms fifth-en-haut\n  head turn left 0.4, tilt left 0.3\n"
      "frame at 3\n  right-foot 1 0.6 level touch\n  arms second\n"
      "frame at 4\n  arms first-arabesque right\n  right-foot 1 0 level support\n"
      "  left-foot 3 0 behind\nbar 2\nframe at 1\n  feet second\n  plie demi\n"
      "frame at 2\n  feet fifth left\n  releve demi\n  arms fourth-en-haut left\n";
  auto r = score::parse(text, "bench.bmn");
  const rules::Preset& p = rules::preset(score::Style::cecchetti);
  std::vector<rules::PoseSpec> out;
  const auto dancers = rules::accumulate(*r.score, p);
  for (const auto& k : dancers[0]) out.push_back(k.spec);
  return out;
}

void BM_SolveKeyPose(benchmark::State& state) {
  const auto all = specs();
  const rules::Solver solver(skeleton::default_dancer(), skeleton::Profile::ballet,
                             rules::Settings{});
  rules::KeyPose out;
  std::size_t i = 0;
  for (auto _ : state) {
    solver.solve(all[i], out);
    benchmark::DoNotOptimize(out.local.data());
    benchmark::ClobberMemory();
    i = (i + 1) % all.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel("mixed class poses");
}
BENCHMARK(BM_SolveKeyPose);

// The same, one pose at a time, to show which rules cost the most.
void BM_SolveEach(benchmark::State& state) {
  const auto all = specs();
  const rules::Solver solver(skeleton::default_dancer(), skeleton::Profile::ballet,
                             rules::Settings{});
  rules::KeyPose out;
  const auto& spec = all[static_cast<std::size_t>(state.range(0))];
  for (auto _ : state) {
    solver.solve(spec, out);
    benchmark::DoNotOptimize(out.local.data());
  }
  static const char* names[] = {"fifth, en bas", "fifth, en haut + head", "tendu",
                                "first arabesque", "second, demi-plie", "fifth, releve"};
  state.SetLabel(names[state.range(0)]);
}
BENCHMARK(BM_SolveEach)->DenseRange(0, 5);

}  // namespace

BENCHMARK_MAIN();
