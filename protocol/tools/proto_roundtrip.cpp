// edgegrasp-proto: encodes a sample session of every message type, feeds the byte stream back
// through the incremental parser in random chunks, and prints each message it gets back.
// Exit status 0 only when every message comes back identical.
#include <cstdio>
#include <cstdlib>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/parser.hpp"

namespace ep = edgegrasp::protocol;

namespace {

std::vector<ep::Envelope> sample_session() {
  std::vector<ep::Envelope> s;
  std::uint32_t seq = 1;
  ep::Hello hello;
  hello.device_id = "arm-01";
  hello.model_id = 0x0123456789ABCDEFull;
  hello.schemes = ep::scheme_bit(ep::Scheme::kLatent) | ep::scheme_bit(ep::Scheme::kJpeg);
  hello.latent_channels = 16;
  hello.downsample = 8;
  s.push_back({seq++, hello});
  s.push_back({seq++, ep::HelloAck{ep::ErrorCode::kOk, 1, 4u << 20, 10000, "welcome"}});
  ep::Frame frame;
  frame.capture_us = 1'700'000'000'000'000ull;
  frame.channels = 16;
  frame.height = 30;
  frame.width = 40;
  frame.image_height = 240;
  frame.image_width = 320;
  frame.scale = 0.5f;
  frame.data.assign(1200, 0x5A);
  s.push_back({seq++, frame});
  ep::Grasps grasps;
  grasps.frame_seq = 3;
  grasps.queue_us = 120;
  grasps.decode_us = 9000;
  grasps.detect_us = 21000;
  grasps.grasps.push_back({160.f, 120.f, 40.f, 20.f, 0.5f, 0.93f, {120.f, 90.f, 200.f, 150.f}, 0});
  s.push_back({seq++, grasps});
  s.push_back({seq++, ep::Ping{42}});
  s.push_back({seq++, ep::Pong{42, 77}});
  s.push_back({seq++, ep::Error{ep::ErrorCode::kBadField, "example"}});
  s.push_back({seq++, ep::Bye{ep::ErrorCode::kOk}});
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const unsigned seed = argc > 1 ? static_cast<unsigned>(std::strtoul(argv[1], nullptr, 10)) : 1u;
  const auto session = sample_session();
  std::vector<std::uint8_t> stream;
  for (const auto& e : session) ep::encode(e, stream);
  std::printf("encoded %zu messages into %zu bytes\n", session.size(), stream.size());

  std::mt19937 rng(seed);
  ep::Parser parser;
  std::size_t got = 0, pos = 0, chunks = 0;
  while (pos < stream.size()) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 64, stream.size() - pos);
    std::span<const std::uint8_t> in(stream.data() + pos, n);
    pos += n;
    ++chunks;
    for (;;) {
      auto ev = parser.next(in);
      if (ev.kind == ep::ParseEvent::Kind::kNeedMore) break;
      if (ev.kind == ep::ParseEvent::Kind::kError) {
        std::printf("parse error: %s (%s)\n", std::string(to_string(ev.error)).c_str(),
                    ev.detail.c_str());
        return 1;
      }
      const auto& m = parser.message();
      const bool same = got < session.size() && ep::to_owned(m) == session[got];
      std::printf("  seq %u %-9s %s\n", m.seq, std::string(to_string(type_of(m.message))).c_str(),
                  same ? "identical" : "DIFFERENT");
      if (!same) return 1;
      ++got;
    }
  }
  std::printf("%zu of %zu messages back identical over %zu chunks (seed %u)\n", got, session.size(),
              chunks, seed);
  return got == session.size() ? 0 : 1;
}
