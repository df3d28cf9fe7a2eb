// Parser throughput on a generated 10,000-frame score (about 70,000 lines, 2 MB): the target is a
// parse in well under 20 ms. Reports bytes per second.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "engine/score/parser.hpp"

namespace {

// kMaxFrames frames, four per 4/4 bar, each with six pose lines.
std::string make_score(std::size_t frames) {
  std::string s =
      "bmn 1\ntitle \"Benchmark\"\nstyle cecchetti\ntempo 96 bpm\nmeter 4/4\n"
      "dancer A \"Odette\"\n\n";
  for (std::size_t f = 0; f < frames; ++f) {
    if (f % 4 == 0) s += "bar " + std::to_string(f / 4 + 1) + "\n";
    s += "frame A at " + std::to_string(f % 4 + 1) + (f % 2 ? ".5" : "") + "\n";
    s += "  right-hand 5.5 0.1 front       # raised arm\n";
    s += "  left-foot 1 0.25 level support demi-pointe\n";
    s += "  arms fourth-en-haut left\n";
    s += "  feet fifth right\n";
    s += "  head turn left 0.4, tilt left 0.3\n";
    s += "  effort time -0.6 weight -0.4\n";
  }
  return s;
}

void BM_ParseScore(benchmark::State& state) {
  const std::string text = make_score(engine::score::kMaxFrames);
  for (auto _ : state) {
    auto result = engine::score::parse(text, "bench.bmn");
    if (!result.ok() || result.score->frames.size() != engine::score::kMaxFrames) {
      state.SkipWithError("the generated score did not parse");
      break;
    }
    benchmark::DoNotOptimize(result);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(text.size()));
  state.counters["lines"] = static_cast<double>(std::count(text.begin(), text.end(), '\n'));
}
BENCHMARK(BM_ParseScore)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
