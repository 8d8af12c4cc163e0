// Encode and decode cost of the messages on the hot path.
#include <benchmark/benchmark.h>

#include <vector>

#include "shoal/fin_cmd_t.hpp"
#include "shoal/image_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/led_rays_t.hpp"
#include "shoal/truth_t.hpp"

namespace {

void BM_ImageEncode(benchmark::State& state) {
  shoal::image_t m{};
  m.width = 256;
  m.height = 192;
  m.size = 256 * 192;
  m.data.assign(static_cast<size_t>(m.size), 17);
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.encode(buf.data(), 0, static_cast<int>(buf.size())));
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(buf.size()));
}
BENCHMARK(BM_ImageEncode);

void BM_ImageDecode(benchmark::State& state) {
  shoal::image_t m{};
  m.width = 256;
  m.height = 192;
  m.size = 256 * 192;
  m.data.assign(static_cast<size_t>(m.size), 17);
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  shoal::image_t out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(out.decode(buf.data(), 0, static_cast<int>(buf.size())));
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(buf.size()));
}
BENCHMARK(BM_ImageDecode);

void BM_TruthEncodeDecode(benchmark::State& state) {
  shoal::truth_t m{};
  m.num_robots = static_cast<int32_t>(state.range(0));
  m.robots.resize(static_cast<size_t>(m.num_robots));
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  shoal::truth_t out;
  for (auto _ : state) {
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    benchmark::DoNotOptimize(out.decode(buf.data(), 0, static_cast<int>(buf.size())));
  }
}
BENCHMARK(BM_TruthEncodeDecode)->Arg(7)->Arg(50);

// Encode then decode into a reused message: the per-message cost on a robot's bus.
template <typename Msg>
void encode_decode(benchmark::State& state, const Msg& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  Msg out;
  for (auto _ : state) {
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    benchmark::DoNotOptimize(out.decode(buf.data(), 0, static_cast<int>(buf.size())));
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(buf.size()));
}

void BM_FinCmdEncodeDecode(benchmark::State& state) {
  shoal::fin_cmd_t m{};
  m.utime = 123456789;
  m.tick = 617;
  m.robot_id = 3;
  m.caudal_hz = 1.2;
  m.pectoral_left_hz = 0.8;
  m.dorsal_hz = 6.0;
  encode_decode(state, m);
}
BENCHMARK(BM_FinCmdEncodeDecode);

// Arg: leaders seen (1 in a leader-follower pair, 6 for a follower inside the hexagon).
void BM_LeaderEstimateEncodeDecode(benchmark::State& state) {
  shoal::leader_estimate_t m{};
  m.utime = 123456789;
  m.tick = 617;
  m.robot_id = 3;
  m.seen = true;
  m.num_leaders = static_cast<int16_t>(state.range(0));
  m.num_blobs = static_cast<int16_t>(3 * m.num_leaders);
  m.leaders.resize(static_cast<size_t>(m.num_leaders));
  for (shoal::leader_obs_t& o : m.leaders) {
    o.bearing_rad = 0.3;
    o.distance_m = 0.5;
    o.position_m[0] = 0.45;
    o.distance_valid = o.heading_valid = true;
    o.num_blobs = 3;
  }
  encode_decode(state, m);
}
BENCHMARK(BM_LeaderEstimateEncodeDecode)->Arg(1)->Arg(6);

// Arg: LED rays one follower sees (3 for one leader; 18 for six robots in view).
void BM_LedRaysEncodeDecode(benchmark::State& state) {
  shoal::led_rays_t m{};
  m.num_rays = static_cast<int16_t>(state.range(0));
  m.rays.assign(static_cast<size_t>(m.num_rays), std::vector<double>{0.6, 0.0, 0.8});
  encode_decode(state, m);
}
BENCHMARK(BM_LedRaysEncodeDecode)->Arg(3)->Arg(18);

}  // namespace
