// proto/: encode + decode of one room frame (1 and 8 dancers x 51 joints), and the wire size
// against a JSON encoding of the same frame (counters: bytes_per_dancer, json_ratio).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "proto/frame.hpp"
#include "proto/tools/examples.hpp"
#include "tests/proto/quat_reference.hpp"

namespace {

constexpr std::size_t kJoints = 51;

struct Room {
  std::vector<std::vector<proto::Quat>> rotations;
  std::vector<proto::DancerPose> poses;
  proto::FrameHeader header{proto::kFlagPlaying, 1200, 20.0, 1718000000123456ull};
};

Room make_room(std::size_t dancers) {
  proto::examples::Rng rng{99};
  Room r;
  r.rotations.resize(dancers);
  for (auto& rot : r.rotations) {
    for (std::size_t j = 0; j < kJoints; ++j) rot.push_back(rng.quat());
  }
  for (std::size_t d = 0; d < dancers; ++d) {
    r.poses.push_back(
        {static_cast<std::uint8_t>(d),
         {static_cast<float>(rng.uniform()), 0.93f, static_cast<float>(rng.uniform())},
         r.rotations[d]});
  }
  return r;
}

// The same frame as JSON text, as a naive JSON protocol would send it.
std::string as_json(const Room& r) {
  nlohmann::json dancers = nlohmann::json::array();
  for (const auto& p : r.poses) {
    nlohmann::json rot = nlohmann::json::array();
    for (const auto& q : p.rotations) rot.push_back(q);
    dancers.push_back({{"index", p.dancer}, {"root", p.root}, {"rotations", std::move(rot)}});
  }
  return nlohmann::json{{"type", "frame"},
                        {"frame", r.header.frame_index},
                        {"time", r.header.score_time},
                        {"sent_us", r.header.send_time_us},
                        {"playing", true},
                        {"dancers", std::move(dancers)}}
      .dump();
}

void BM_EncodeDecode(benchmark::State& state) {
  const auto dancers = static_cast<std::size_t>(state.range(0));
  const Room room = make_room(dancers);
  std::vector<std::uint8_t> buf(proto::frame_size(dancers, kJoints));
  std::vector<proto::Quat> out(kJoints);
  for (auto _ : state) {
    const auto e = proto::encode_frame(room.header, kJoints, room.poses, buf);
    const auto d = proto::decode_frame(std::span(buf.data(), e.size), kJoints);
    for (std::size_t i = 0; i < d.frame.dancer_count(); ++i) d.frame.rotations(i, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double json_bytes = static_cast<double>(as_json(room).size());
  state.counters["frame_bytes"] = static_cast<double>(buf.size());
  state.counters["bytes_per_dancer"] =
      static_cast<double>(buf.size() - proto::kFrameHeaderSize) / static_cast<double>(dancers);
  state.counters["json_bytes"] = json_bytes;
  state.counters["json_ratio"] = json_bytes / static_cast<double>(buf.size());
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * buf.size()));
}
BENCHMARK(BM_EncodeDecode)->Arg(1)->Arg(8);

void BM_Encode(benchmark::State& state) {
  const auto dancers = static_cast<std::size_t>(state.range(0));
  const Room room = make_room(dancers);
  std::vector<std::uint8_t> buf(proto::frame_size(dancers, kJoints));
  for (auto _ : state) {
    benchmark::DoNotOptimize(proto::encode_frame(room.header, kJoints, room.poses, buf));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Encode)->Arg(1)->Arg(8);

void BM_JsonEncode(benchmark::State& state) {  // for comparison: what JSON would cost
  const Room room = make_room(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(as_json(room));
}
BENCHMARK(BM_JsonEncode)->Arg(1)->Arg(8);

// One rotation packed: the packer (proto::pack_quat) and the defining algorithm it reproduces
// byte for byte (tests/proto/quat_reference.hpp), over the same 4,096 random rotations.
using Packed = std::span<std::uint8_t, proto::kPackedQuatSize>;
using Packer = bool (*)(const proto::Quat&, Packed) noexcept;
template <Packer Pack>
void pack_rotations(benchmark::State& state) {
  proto::examples::Rng rng{42};
  std::vector<proto::Quat> qs(4096);
  for (auto& q : qs) q = rng.quat();
  std::vector<std::uint8_t> out(qs.size() * proto::kPackedQuatSize);
  for (auto _ : state) {
    std::uint8_t* p = out.data();
    for (const auto& q : qs) {
      Pack(q, Packed(p, proto::kPackedQuatSize));
      p += proto::kPackedQuatSize;
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * qs.size()));
}
void BM_PackQuat(benchmark::State& state) { pack_rotations<proto::pack_quat>(state); }
void BM_PackQuatReference(benchmark::State& state) {
  pack_rotations<proto::reference::pack_quat>(state);
}
BENCHMARK(BM_PackQuat);
BENCHMARK(BM_PackQuatReference);

// The same 4,096 rotations through proto::pack_quats, one dancer's 51 at a time as encode_frame
// packs them, along each of its paths (arg: proto::detail::PackPath).
void BM_PackQuats(benchmark::State& state) {
  const auto path = static_cast<proto::detail::PackPath>(state.range(0));
  if (!proto::detail::pack_path_available(path)) {
    state.SkipWithError("path not available on this processor");
    return;
  }
  proto::examples::Rng rng{42};
  std::vector<proto::Quat> qs(4096);
  for (auto& q : qs) q = rng.quat();
  std::vector<std::uint8_t> out(qs.size() * proto::kPackedQuatSize);
  for (auto _ : state) {
    for (std::size_t i = 0; i < qs.size(); i += kJoints) {
      const std::size_t n = std::min(kJoints, qs.size() - i);
      proto::detail::pack_quats_with(
          path, std::span(qs.data() + i, n),
          std::span(out.data() + i * proto::kPackedQuatSize, n * proto::kPackedQuatSize));
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * qs.size()));
}
BENCHMARK(BM_PackQuats)
    ->ArgName("path")
    ->Arg(static_cast<int>(proto::detail::PackPath::one_by_one))
    ->Arg(static_cast<int>(proto::detail::PackPath::portable_lanes))
    ->Arg(static_cast<int>(proto::detail::PackPath::avx2_lanes));

}  // namespace

BENCHMARK_MAIN();
