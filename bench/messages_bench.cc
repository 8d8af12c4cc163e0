// Encode and decode cost of the messages on the hot path.
#include <benchmark/benchmark.h>

#include <vector>

#include "shoal/image_t.hpp"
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

}  // namespace
