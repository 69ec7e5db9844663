#include "sample_messages.hpp"

#include <numbers>

#include "edgegrasp/test_support/latent_frame.hpp"

namespace edgegrasp::protocol::testing {

std::string golden_path(const std::string& stem) {
  return std::string(EDGEGRASP_TEST_DATA_DIR) + "/protocol/" + stem + ".hex";
}

std::vector<std::pair<std::string, Envelope>> golden_messages() {
  std::vector<std::pair<std::string, Envelope>> v;
  Hello hello;
  hello.device_id = "arm-01";
  hello.model_id = 0x0123456789ABCDEFull;
  hello.schemes = scheme_bit(Scheme::kLatent) | scheme_bit(Scheme::kJpeg);
  hello.latent_channels = 16;
  hello.downsample = 8;
  v.emplace_back("hello", Envelope{1, hello});
  v.emplace_back("hello_ack_accepted",
                 Envelope{1, HelloAck{ErrorCode::kOk, 1, 4u << 20, 10000, "welcome"}});
  v.emplace_back("hello_ack_refused",
                 Envelope{1, HelloAck{ErrorCode::kUnknownModel, 0, 0, 0, "unknown model"}});

  Frame latent = test_support::latent_frame({0x00, 0x01, 0x02, 0x03, 0xFC, 0xFD, 0xFE, 0xFF});
  latent.capture_us = 1'700'000'000'000'000ull;
  v.emplace_back("frame_latent", Envelope{2, latent});

  Frame raw;
  raw.capture_us = 5;
  raw.scheme = Scheme::kRaw;
  raw.channels = 3;
  raw.height = raw.width = raw.image_height = raw.image_width = 2;
  raw.scale = 1.0f / 255.0f;
  for (std::uint8_t i = 0; i < 12; ++i) raw.data.push_back(i);
  v.emplace_back("frame_raw", Envelope{3, raw});

  Frame jpeg;
  jpeg.capture_us = 6;
  jpeg.scheme = Scheme::kJpeg;
  jpeg.channels = 3;
  jpeg.height = jpeg.width = jpeg.image_height = jpeg.image_width = 8;
  jpeg.scale = 1.0f / 255.0f;
  jpeg.data = {0xFF, 0xD8, 0xFF, 0xE0, 0xFF, 0xD9};
  v.emplace_back("frame_jpeg", Envelope{4, jpeg});

  Grasps grasps;
  grasps.frame_seq = 2;
  grasps.queue_us = 120;
  grasps.decode_us = 9000;
  grasps.detect_us = 21000;
  grasps.grasps.push_back({160.f, 120.f, 40.f, 20.f, 0.5f, 0.75f, {120.f, 90.f, 200.f, 150.f}, 0});
  grasps.grasps.push_back({10.5f, 20.25f, 8.f, 4.f, -1.5f, 0.125f, {0.f, 0.f, 30.f, 40.f}, 1});
  v.emplace_back("grasps", Envelope{2, grasps});
  v.emplace_back("grasps_empty", Envelope{3, Grasps{3, 0, 0, 0, {}}});
  v.emplace_back("ping", Envelope{7, Ping{42}});
  v.emplace_back("pong", Envelope{7, Pong{42, 77}});
  v.emplace_back("error", Envelope{9, Error{ErrorCode::kBadField, "frame.shape"}});
  v.emplace_back("bye", Envelope{10, Bye{ErrorCode::kOk}});
  return v;
}

namespace {

template <typename T, typename L, typename H>
T uniform(std::mt19937& rng, L lo, H hi) {
  return static_cast<T>(std::uniform_int_distribution<long long>(static_cast<long long>(lo),
                                                                 static_cast<long long>(hi))(rng));
}
float uniformf(std::mt19937& rng, float lo, float hi) {
  return std::uniform_real_distribution<float>(lo, hi)(rng);
}
std::string random_text(std::mt19937& rng, std::size_t max_len) {
  std::string s(uniform<std::size_t>(rng, 0, max_len), ' ');
  for (auto& c : s) c = static_cast<char>(uniform<int>(rng, 32, 126));
  return s;
}

}  // namespace

Envelope random_message(std::mt19937& rng, std::uint32_t seq) {
  switch (uniform<int>(rng, 1, 8)) {
    case 1: {
      Hello m;
      m.device_id = "dev-" + std::to_string(uniform<int>(rng, 0, 99999));
      m.model_id = uniform<std::uint64_t>(rng, 1, 1ll << 62);
      m.schemes = scheme_bit(Scheme::kLatent) |
                  (uniform<int>(rng, 0, 1) != 0 ? scheme_bit(Scheme::kRaw) : 0u);
      m.latent_channels = uniform<std::uint16_t>(rng, 1, 64);
      m.downsample = 8;
      return {seq, m};
    }
    case 2:
      return {seq, HelloAck{ErrorCode::kOk, 1, uniform<std::uint32_t>(rng, 1, 1u << 24), 5000,
                            random_text(rng, 256)}};
    case 3: {
      Frame m;
      m.capture_us = uniform<std::uint64_t>(rng, 0, 1ll << 60);
      m.channels = uniform<std::uint16_t>(rng, 1, 32);
      m.height = uniform<std::uint16_t>(rng, 1, 64);
      m.width = uniform<std::uint16_t>(rng, 1, 64);
      m.image_height = uniform<std::uint16_t>(rng, 1, 480);
      m.image_width = uniform<std::uint16_t>(rng, 1, 640);
      m.scale = uniformf(rng, 0.01f, 4.0f);
      m.data.resize(2 * uniform<std::size_t>(rng, 2, 2000));
      for (auto& b : m.data) b = uniform<std::uint8_t>(rng, 0, 255);
      return {seq, m};
    }
    case 4: {
      Grasps m;
      m.frame_seq = uniform<std::uint32_t>(rng, 0, 1u << 31);
      m.grasps.resize(uniform<std::size_t>(rng, 0, 20));
      for (auto& g : m.grasps) {
        g.cx = uniformf(rng, 0, 320);
        g.cy = uniformf(rng, 0, 240);
        g.width = uniformf(rng, 0, 100);
        g.height = uniformf(rng, 0, 50);
        g.angle = uniformf(rng, -std::numbers::pi_v<float> / 2, 1.5f);
        g.score = uniformf(rng, 0, 1);
        g.object = {1, 2, 3, 4};
        g.object_id = uniform<std::uint16_t>(rng, 0, 9);
      }
      return {seq, m};
    }
    case 5:
      return {seq, Ping{uniform<std::uint64_t>(rng, 0, 1ll << 62)}};
    case 6:
      return {seq, Pong{uniform<std::uint64_t>(rng, 0, 1ll << 62),
                        uniform<std::uint64_t>(rng, 0, 1ll << 62)}};
    case 7:
      return {seq, Error{static_cast<ErrorCode>(uniform<std::uint16_t>(rng, 1, 16)),
                         random_text(rng, 1024)}};
    default:
      return {seq, Bye{static_cast<ErrorCode>(uniform<std::uint16_t>(rng, 0, 16))}};
  }
}

}  // namespace edgegrasp::protocol::testing
