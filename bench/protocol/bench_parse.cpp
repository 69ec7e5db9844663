// Parse throughput of the incremental parser against memcpy of the same bytes (the baseline: the
// least any receiver must do with a byte it reads). Streams: latent FRAMEs of a given payload
// size, and a mix of small control messages; fed in 16 KiB chunks as a TLS record would be.
#include <benchmark/benchmark.h>

#include <cstring>
#include <vector>

#include "common/ratio_reporter.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"
#include "edgegrasp/test_support/latent_frame.hpp"

namespace ep = edgegrasp::protocol;

namespace {

constexpr std::size_t kChunk = 16 * 1024;

std::vector<std::uint8_t> latent_stream(std::size_t payload_bytes, std::size_t frames) {
  std::vector<std::uint8_t> out;
  for (std::uint32_t i = 0; i < frames; ++i) {
    const ep::Frame f = edgegrasp::test_support::latent_frame(
        std::vector<std::uint8_t>(payload_bytes, static_cast<std::uint8_t>(i)));
    ep::encode(ep::Envelope{i + 1, f}, out);
  }
  return out;
}

std::vector<std::uint8_t> control_stream(std::size_t messages) {
  std::vector<std::uint8_t> out;
  for (std::uint32_t i = 0; i < messages; ++i) {
    if (i % 2 == 0) {
      ep::encode(ep::Envelope{i + 1, ep::Ping{i}}, out);
    } else {
      ep::Grasps g;
      g.frame_seq = i;
      g.grasps.resize(3, ep::Grasp{10, 10, 20, 10, 0.25f, 0.5f, {0, 0, 30, 30}, 0});
      ep::encode(ep::Envelope{i + 1, g}, out);
    }
  }
  return out;
}

std::vector<std::uint8_t> stream_for(const benchmark::State& state) {
  const auto payload = static_cast<std::size_t>(state.range(0));
  return payload == 0 ? control_stream(4096) : latent_stream(payload, (4u << 20) / payload + 1);
}

void BM_Memcpy(benchmark::State& state) {
  const auto stream = stream_for(state);
  std::vector<std::uint8_t> sink(kChunk);
  for (auto _ : state) {
    for (std::size_t pos = 0; pos < stream.size(); pos += kChunk) {
      const std::size_t n = std::min(kChunk, stream.size() - pos);
      std::memcpy(sink.data(), stream.data() + pos, n);
      benchmark::DoNotOptimize(sink.data());
      benchmark::ClobberMemory();
    }
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(stream.size()));
}

void BM_Parse(benchmark::State& state) {
  const auto stream = stream_for(state);
  std::size_t messages = 0;
  for (auto _ : state) {
    ep::Parser parser(ep::Limits{ep::kMaxPayloadCeiling});
    for (std::size_t pos = 0; pos < stream.size(); pos += kChunk) {
      std::span<const std::uint8_t> in(stream.data() + pos, std::min(kChunk, stream.size() - pos));
      for (;;) {
        const auto ev = parser.next(in);
        if (ev.kind == ep::ParseEvent::Kind::kNeedMore) break;
        if (ev.kind == ep::ParseEvent::Kind::kError) {
          state.SkipWithError("parse error");
          return;
        }
        ++messages;
        benchmark::DoNotOptimize(parser.message());
      }
    }
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(stream.size()));
  state.counters["messages"] =
      benchmark::Counter(static_cast<double>(messages), benchmark::Counter::kIsRate);
}

// 0 = control messages; else latent FRAME payload bytes (1.2 KB ~ 0.13 bpp at 320x240).
BENCHMARK(BM_Memcpy)->Arg(0)->Arg(1200)->Arg(16384)->Arg(262144);
BENCHMARK(BM_Parse)->Arg(0)->Arg(1200)->Arg(16384)->Arg(262144);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  edgegrasp::bench::RatioReporter reporter(
      {std::pair<std::string, std::string>{"BM_Parse", "BM_Memcpy"}});
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
