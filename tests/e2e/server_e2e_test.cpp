// The real edgegrasp-server process, TLS 1.3 with mutual authentication, the shipped models
// (models/codec operating point 0, models/detector), latents made by the edge firmware's own
// encoder tool from a real photo crop, and independent clients (openssl s_client, raw TCP).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "edgegrasp/link/connection.hpp"
#include "edgegrasp/protocol/encoder.hpp"
#include "edgegrasp/protocol/header.hpp"
#include "edgegrasp/server/infer/backend.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/frame_input.hpp"
#include "edgegrasp/server/infer/image_batch.hpp"
#include "edgegrasp/server/infer/latent_decoder.hpp"
#include "edgegrasp/test_support/test_pki.hpp"
#include "server_process.hpp"

namespace fs = std::filesystem;
namespace ep = edgegrasp::protocol;
namespace el = edgegrasp::link;
namespace ei = edgegrasp::server::infer;
using namespace std::chrono_literals;

using edgegrasp::test::run_capture;
using edgegrasp::test::ServerProcess;
using edgegrasp::test::work_dir;

namespace {

const std::string kSrc = EDGEGRASP_SOURCE_DIR;
const std::string kEgm = kSrc + "/models/codec/encoder_0.egm";
const std::string kDecoderPt = kSrc + "/models/codec/decoder_0.pt";
const std::string kDecoderOnnx = kSrc + "/models/codec/decoder_0.onnx";
const std::string kPhoto = kSrc + "/models/golden/qvga_240x320.rgb";  // 240 x 320 RGB crop
constexpr std::uint16_t kH = 240, kW = 320;

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The edge firmware's encoder on the photo: the bitstream a robot would send.
const std::vector<std::uint8_t>& captured_latent() {
  static const std::vector<std::uint8_t> bytes = [] {
    const auto out = (work_dir() / "photo.rans").string();
    const auto [rc, log] = run_capture(std::string(EDGEGRASP_ENCODE_BIN) + " " + kEgm + " " +
                                       kPhoto + " " + out + " --raw 240 320");
    if (rc != 0) throw std::runtime_error("edgegrasp-encode failed: " + log);
    return read_bytes(out);
  }();
  return bytes;
}

ep::Frame latent_frame(const ei::CodecModel& m) {
  ep::Frame f;
  f.scheme = ep::Scheme::kLatent;
  f.channels = m.latent_channels;
  f.height = static_cast<std::uint16_t>((kH + m.downsample - 1) / m.downsample);
  f.width = static_cast<std::uint16_t>((kW + m.downsample - 1) / m.downsample);
  f.image_height = kH;
  f.image_width = kW;
  f.scale = 0.25f;
  f.data = captured_latent();
  return f;
}

ep::Hello hello(const std::string& device, const ei::CodecModel& m) {
  ep::Hello h;
  h.device_id = device;
  h.model_id = m.model_id;
  h.schemes = ep::scheme_bit(ep::Scheme::kLatent) | ep::scheme_bit(ep::Scheme::kJpeg);
  h.latent_channels = m.latent_channels;
  h.downsample = m.downsample;
  return h;
}

// Codec v2 for the end-to-end tests: the golden bundle (tests/data/codec_v2/bundle.egc, models/
// FORMAT.md §5: the random golden encoder, h_a, h_s, the scale tables). The server pairs it with
// decoder_0, the v1 point 0's graph (C = 64, f = 8 match: these tests check the path, not the
// picture). A v2 robot's frames: the edge firmware's own v2 encoder (edgegrasp-encode with the
// bundle) on the photo, and the Python pipeline's whole v2 FRAME data of a 96 x 128 image
// (b_96x128.frame.bin).
const std::string kV2 = kSrc + "/tests/data/codec_v2/";
const std::string kV2Bundle = kV2 + "bundle.egc";

std::vector<std::string> v2_codec_args() {
  return {"--codec", kV2Bundle + "=" + (EDGEGRASP_HAS_TORCH ? kDecoderPt : kDecoderOnnx)};
}

const std::vector<std::uint8_t>& captured_latent_v2() {
  static const std::vector<std::uint8_t> bytes = [] {
    const auto out = (work_dir() / "photo.v2").string();
    const auto [rc, log] = run_capture(std::string(EDGEGRASP_ENCODE_BIN) + " " + kV2Bundle + " " +
                                       kPhoto + " " + out + " --raw 240 320");
    if (rc != 0) throw std::runtime_error("edgegrasp-encode (v2) failed: " + log);
    return read_bytes(out);
  }();
  return bytes;
}

// The edge encoder's v2 frame of the 240 x 320 photo.
ep::Frame v2_photo_frame(const ei::CodecModel& m) {
  auto f = latent_frame(m);
  f.scale = m.latent_step;
  f.data = captured_latent_v2();
  return f;
}

// The Python pipeline's v2 frame of a 96 x 128 image.
ep::Frame v2_golden_frame(const ei::CodecModel& m) {
  ep::Frame f;
  f.scheme = ep::Scheme::kLatent;
  f.channels = m.latent_channels;
  f.height = 12;
  f.width = 16;
  f.image_height = 96;
  f.image_width = 128;
  f.scale = m.latent_step;
  f.data = read_bytes(kV2 + "b_96x128.frame.bin");
  return f;
}

void expect_valid_grasps(const ep::Grasps& g) {
  for (const auto& grasp : g.grasps) {
    EXPECT_TRUE(std::isfinite(grasp.cx) && std::isfinite(grasp.cy));
    EXPECT_GE(grasp.score, 0.0f);
    EXPECT_LE(grasp.score, 1.0f);
    EXPECT_GE(grasp.angle, -static_cast<float>(M_PI) / 2 - 1e-5f);
    EXPECT_LT(grasp.angle, static_cast<float>(M_PI) / 2 + 1e-5f);
    // The object box is the grasp's region proposal: a non-empty box inside the image.
    EXPECT_GE(grasp.object.x0, 0.0f);
    EXPECT_GE(grasp.object.y0, 0.0f);
    EXPECT_LT(grasp.object.x0, grasp.object.x1);
    EXPECT_LT(grasp.object.y0, grasp.object.y1);
    EXPECT_LE(grasp.object.x1, static_cast<float>(kW));
    EXPECT_LE(grasp.object.y1, static_cast<float>(kH));
  }
}

}  // namespace

// Given the server with TLS and two allowlisted robots, when each sends latents of a real photo,
// then each gets GRASPS naming its frames, and /metrics counts them and passes promtool.
TEST(E2E, Latents_RealRobotsOverTlsGetGrasps) {
  const auto model = ei::load_codec_model(kEgm);
  ServerProcess server;
  std::vector<std::thread> robots;
  std::atomic<int> answered{0};
  for (const std::string device : {"robot-1", "robot-2"}) {
    robots.emplace_back([&, device] {
      el::Connection c(server.client(device));
      const auto ack = c.hello(hello(device, model));
      ASSERT_EQ(ack.status, ep::ErrorCode::kOk) << ack.reason;
      for (int i = 0; i < 3; ++i) {
        const auto seq = c.send(latent_frame(model));
        const auto m = c.receive();
        ASSERT_TRUE(m.has_value());
        const auto* g = std::get_if<ep::Grasps>(&m->message);
        ASSERT_NE(g, nullptr) << ep::to_string(ep::type_of(m->message));
        EXPECT_EQ(g->frame_seq, seq);
        EXPECT_GT(g->decode_us, 0U);
        EXPECT_GT(g->detect_us, 0U);
        expect_valid_grasps(*g);
        ++answered;
      }
      c.send(ep::Bye{});
      const auto bye = c.receive();
      ASSERT_TRUE(bye.has_value());
      EXPECT_TRUE(std::holds_alternative<ep::Bye>(bye->message));
    });
  }
  for (auto& r : robots) r.join();
  EXPECT_EQ(answered.load(), 6);

  const auto metrics = run_capture("curl -s --max-time 10 http://127.0.0.1:" +
                                   std::to_string(server.metrics_port()) + "/metrics");
  ASSERT_EQ(metrics.first, 0) << metrics.second;
  EXPECT_NE(metrics.second.find("edgegrasp_frames_answered_total{device=\"robot-1\"} 3"),
            std::string::npos)
      << metrics.second;
  EXPECT_NE(metrics.second.find("edgegrasp_frames_answered_total{device=\"robot-2\"} 3"),
            std::string::npos);
  const std::string promtool = EDGEGRASP_PROMTOOL;
  if (!promtool.empty()) {
    const auto path = (work_dir() / "metrics.txt").string();
    std::ofstream(path) << metrics.second;
    const auto check = run_capture(promtool + " check metrics < " + path);
    EXPECT_EQ(check.first, 0) << check.second;
    EXPECT_EQ(check.second, "") << check.second;
  }
  const auto ready = run_capture(
      "curl -s -o /dev/null -w '%{http_code}' --max-time 10 "
      "http://127.0.0.1:" +
      std::to_string(server.metrics_port()) + "/readyz");
  EXPECT_EQ(ready.second, "200");
  EXPECT_EQ(server.terminate(), 0) << server.log();
}

// Given the TLS server, openssl s_client as an independent client is refused without a client
// certificate, with one from another CA and with TLS 1.2, and a plaintext client gets no
// protocol byte back; the same s_client with a deployment certificate completes TLS 1.3.
TEST(E2E, Tls_IndependentClientsWithoutValidCertificateRefused) {
  ServerProcess server;
  const auto& pki = edgegrasp::test_support::test_pki_dir();

  const auto good = server.s_client("-tls1_3 -cert " + pki + "/devices/robot-1.crt -key " + pki +
                                    "/devices/robot-1.key");
  EXPECT_NE(good.find("TLSv1.3"), std::string::npos) << good;
  EXPECT_NE(good.find("Verify return code: 0 (ok)"), std::string::npos) << good;
  EXPECT_EQ(good.find("alert"), std::string::npos) << good;

  const auto no_cert = server.s_client("-tls1_3");
  EXPECT_NE(no_cert.find("alert certificate required"), std::string::npos) << no_cert;

  const auto other_ca = server.s_client("-tls1_3 -cert " + pki + "/other-ca/robot-1.crt -key " +
                                        pki + "/other-ca/robot-1.key");
  EXPECT_NE(other_ca.find("alert unknown ca"), std::string::npos) << other_ca;

  const auto tls12 = server.s_client("-tls1_2 -cert " + pki + "/devices/robot-1.crt -key " + pki +
                                     "/devices/robot-1.key");
  EXPECT_NE(tls12.find("alert protocol version"), std::string::npos) << tls12;

  // A plaintext robot: a valid HELLO frame straight onto TCP.
  boost::asio::io_context io;
  boost::asio::ip::tcp::socket s(io);
  s.connect({boost::asio::ip::make_address("127.0.0.1"), server.port()});
  ep::Hello h;
  h.device_id = "robot-1";
  h.schemes = ep::scheme_bit(ep::Scheme::kJpeg);
  boost::asio::write(s, boost::asio::buffer(ep::encode(ep::Envelope{1, h})));
  std::vector<std::uint8_t> reply(4096);
  boost::system::error_code err;
  const auto n = boost::asio::read(s, boost::asio::buffer(reply), err);  // until the server closes
  EXPECT_TRUE(err == boost::asio::error::eof || err == boost::asio::error::connection_reset)
      << err.message();
  const bool protocol_reply =
      n >= 4 && std::equal(ep::kMagic.begin(), ep::kMagic.end(), reply.begin());
  EXPECT_FALSE(protocol_reply) << "plaintext client got a protocol frame";

  const auto metrics = run_capture("curl -s --max-time 10 http://127.0.0.1:" +
                                   std::to_string(server.metrics_port()) + "/metrics");
  EXPECT_NE(metrics.second.find("edgegrasp_connections_refused_total"), std::string::npos);
  EXPECT_EQ(metrics.second.find("edgegrasp_connections_refused_total 0\n"), std::string::npos)
      << metrics.second;
  EXPECT_EQ(server.terminate(), 0) << server.log();
}

// Given one server holding codec point 0 (v1 model file) and a v2 bundle, when a v1 robot (the
// edge's v1 encoder on the photo) and a v2 robot (the edge's v2 encoder on the photo, and the
// Python pipeline's frame of another size) send latents at the same time over TLS, then each gets
// GRASPS for every frame (each decoded with its own model's layout); when the v2 robot then sends
// a corrupt v2 stream, it gets ERROR bad_field and its connection is closed, and the v1 robot is
// still served.
TEST(E2E, LatentsV1AndV2_OneServerServesBothRobotsAtOnce) {
  const auto v1 = ei::load_codec_model(kEgm);
  const auto v2 = ei::load_codec_model(kV2Bundle);
  ASSERT_EQ(v2.version, ei::CodecVersion::kV2);
  ServerProcess server(v2_codec_args());
  EXPECT_NE(server.log().find("(v2 bundle"), std::string::npos) << server.log();
  EXPECT_NE(server.log().find("(v1 model file"), std::string::npos) << server.log();
  el::Connection c1(server.client("robot-1"));
  el::Connection c2(server.client("robot-2"));
  ASSERT_EQ(c1.hello(hello("robot-1", v1)).status, ep::ErrorCode::kOk);
  const auto ack2 = c2.hello(hello("robot-2", v2));
  ASSERT_EQ(ack2.status, ep::ErrorCode::kOk) << ack2.reason;
  std::atomic<int> answered{0};
  const auto robot = [&](el::Connection& c, const std::vector<ep::Frame>& frames) {
    for (int i = 0; i < 4; ++i) {
      const auto& frame = frames[static_cast<std::size_t>(i) % frames.size()];
      const auto seq = c.send(frame);
      const auto m = c.receive();
      ASSERT_TRUE(m.has_value());
      const auto* g = std::get_if<ep::Grasps>(&m->message);
      ASSERT_NE(g, nullptr) << ep::to_string(ep::type_of(m->message));
      EXPECT_EQ(g->frame_seq, seq);
      EXPECT_GT(g->decode_us, 0U);
      for (const auto& grasp : g->grasps) {
        EXPECT_LE(grasp.object.x1, static_cast<float>(frame.image_width));
        EXPECT_LE(grasp.object.y1, static_cast<float>(frame.image_height));
      }
      ++answered;
    }
  };
  // The edge's v2 stream is not the v1 one: the server could not take one for the other.
  ASSERT_NE(captured_latent_v2(), captured_latent());
  std::thread r1([&] { robot(c1, {latent_frame(v1)}); });
  std::thread r2([&] { robot(c2, {v2_photo_frame(v2), v2_golden_frame(v2)}); });
  r1.join();
  r2.join();
  EXPECT_EQ(answered.load(), 8);

  auto corrupt = v2_photo_frame(v2);
  corrupt.data[corrupt.data.size() - 5] ^= 0x33;  // inside the y stream
  c2.send(corrupt);
  const auto err = c2.receive();
  ASSERT_TRUE(err.has_value());
  const auto* e = std::get_if<ep::Error>(&err->message);
  ASSERT_NE(e, nullptr) << ep::to_string(ep::type_of(err->message));
  EXPECT_EQ(e->code, ep::ErrorCode::kBadField) << e->text;
  EXPECT_NE(e->text.find("y stream"), std::string::npos) << e->text;
  EXPECT_FALSE(c2.receive(10s).has_value()) << "the connection stayed open";

  const auto seq = c1.send(latent_frame(v1));
  const auto g = c1.receive();
  ASSERT_TRUE(g.has_value());
  ASSERT_TRUE(std::holds_alternative<ep::Grasps>(g->message));
  EXPECT_EQ(std::get<ep::Grasps>(g->message).frame_seq, seq);
  EXPECT_EQ(server.terminate(), 0) << server.log();
}

// Given a server holding v1 point 0 and a v2 bundle, HELLO naming a v2 id it does not hold is
// refused unknown_model, the reason listing the ids it holds and their versions.
TEST(E2E, HelloV2_UnheldBundleIdIsUnknownModel) {
  const auto v2 = ei::load_codec_model(kV2Bundle);
  ServerProcess server(v2_codec_args());
  el::Connection c(server.client("robot-2"));
  auto h = hello("robot-2", v2);
  h.model_id ^= 0x100;
  const auto ack = c.hello(h);
  EXPECT_EQ(ack.status, ep::ErrorCode::kUnknownModel);
  EXPECT_NE(ack.reason.find("not held"), std::string::npos) << ack.reason;
  char held[32];
  std::snprintf(held, sizeof held, "%#018llx (v2)", static_cast<unsigned long long>(v2.model_id));
  EXPECT_NE(ack.reason.find(held), std::string::npos) << ack.reason;
  EXPECT_EQ(server.terminate(), 0) << server.log();
}

TEST(E2E, Hello_UnknownModelAndForeignIdentityRefusedWithReason) {
  const auto model = ei::load_codec_model(kEgm);
  ServerProcess server;
  {
    el::Connection c(server.client("robot-1"));
    auto h = hello("robot-1", model);
    h.model_id ^= 1;
    const auto ack = c.hello(h);
    EXPECT_EQ(ack.status, ep::ErrorCode::kUnknownModel);
    EXPECT_NE(ack.reason.find("not held"), std::string::npos) << ack.reason;
  }
  {
    el::Connection c(server.client("robot-2"));
    const auto ack = c.hello(hello("robot-1", model));  // robot-2's certificate
    EXPECT_EQ(ack.status, ep::ErrorCode::kUnauthorized);
  }
  {
    el::Connection c(server.client("intruder"));  // valid certificate, not on the allowlist
    const auto ack = c.hello(hello("intruder", model));
    EXPECT_EQ(ack.status, ep::ErrorCode::kUnauthorized);
  }
  EXPECT_EQ(server.terminate(), 0) << server.log();
}

// Given a frame in flight, when the server gets SIGTERM, then the robot still gets its GRASPS,
// then BYE(shutting_down), new connections are refused, and the process exits 0.
TEST(E2E, Sigterm_DrainsInFlightFrameSendsByeExitsZero) {
  const auto model = ei::load_codec_model(kEgm);
  ServerProcess server;
  el::Connection c(server.client("robot-1"));
  ASSERT_EQ(c.hello(hello("robot-1", model)).status, ep::ErrorCode::kOk);
  c.send(latent_frame(model));  // warm-up: the first inference is the slowest
  ASSERT_TRUE(c.receive().has_value());
  const auto seq = c.send(latent_frame(model));
  std::thread stopper([&] { EXPECT_EQ(server.terminate(), 0) << server.log(); });
  const auto g = c.receive();
  ASSERT_TRUE(g.has_value());
  ASSERT_TRUE(std::holds_alternative<ep::Grasps>(g->message));
  EXPECT_EQ(std::get<ep::Grasps>(g->message).frame_seq, seq);
  const auto b = c.receive();
  ASSERT_TRUE(b.has_value());
  ASSERT_TRUE(std::holds_alternative<ep::Bye>(b->message));
  EXPECT_EQ(std::get<ep::Bye>(b->message).reason, ep::ErrorCode::kShuttingDown);
  stopper.join();
  EXPECT_NE(server.log().find("drain"), std::string::npos);
}

// The paper: "without the corresponding decoder parameters, there is no way to reconstruct the
// picture". The decoder ships with every server (models/codec/decoder_*.pt|onnx), so anyone who
// captures a latent on the wire reconstructs the photo with it, as below. That is why the channel
// is TLS 1.3 with mutual authentication, not obscurity.
TEST(E2E, PublicDecoder_ReconstructsCapturedLatent) {
  const auto model = ei::load_codec_model(kEgm);
  const auto symbols = ei::latent_symbols(latent_frame(model), model);  // the eavesdropper's view
  ei::BackendOptions o;
  o.kind = EDGEGRASP_HAS_TORCH ? "torch" : "opencv";
  o.graphs[0] = {EDGEGRASP_HAS_TORCH ? kDecoderPt : kDecoderOnnx, {"latent"}, {"rgb"}};
  const auto rgb =
      ei::make_backend(o)->run(ei::Graph::kDecoder, std::span<const ei::Tensor>(&symbols, 1));
  const ei::ImageView crop[] = {{&rgb.at(0), 0, kH, kW}};
  const ei::ImageBatch cropped(crop);
  const auto& image = cropped.tensor();
  const auto photo = read_bytes(kPhoto);  // HWC uint8
  double se = 0;
  const std::size_t plane = std::size_t{kH} * kW;
  for (std::size_t i = 0; i < plane; ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      const double d =
          static_cast<double>(std::clamp(image.data[c * plane + i], 0.0f, 1.0f)) * 255.0 -
          photo[3 * i + c];
      se += d * d;
    }
  }
  const double psnr = 10.0 * std::log10(255.0 * 255.0 / (se / (3.0 * plane)));
  // models/codec/manifest.json reports about 30 dB for this operating point at 320x240; 20 dB is
  // a recognisable picture (a random image scores about 8 dB against this photo).
  EXPECT_GT(psnr, 20.0) << "PSNR " << psnr;
  RecordProperty("psnr_db", std::to_string(psnr));
}

#ifdef EDGEGRASP_DEMO_CLIENT_BIN
// Given the server with TLS and the robot side of `make demo`, when the demo client encodes two
// shipped sample scenes with the int8 encoder and sends them, then it exits 0 having printed one
// line per frame (bytes, latency, grasps, the rectangle metric) and written an annotated image of
// each scene.
TEST(E2E, DemoClient_EncodesScenesSendsThemAndDrawsTheGrasps) {
  ServerProcess server;
  const auto scenes = work_dir() / "demo-scenes";
  const auto out = work_dir() / "demo-out";
  fs::create_directories(scenes);
  for (const char* stem : {"pcd0000", "pcd0001"}) {
    for (const char* suffix : {"r.png", "cpos.txt"}) {
      fs::copy_file(kSrc + "/demo/scenes/" + stem + suffix, scenes / (std::string(stem) + suffix),
                    fs::copy_options::overwrite_existing);
    }
  }
  const auto& pki = edgegrasp::test_support::test_pki_dir();
  const auto [rc, log] = run_capture(
      std::string(EDGEGRASP_DEMO_CLIENT_BIN) + " --port " + std::to_string(server.port()) +
      " --ca " + pki + "/ca.crt --cert " + pki + "/devices/robot-1.crt --key " + pki +
      "/devices/robot-1.key --device robot-1 --egm " + kEgm + " --scenes " + scenes.string() +
      " --out " + out.string() + " --label e2e");
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("[e2e] pcd0000r.png: "), std::string::npos) << log;
  EXPECT_NE(log.find("[e2e] pcd0001r.png: "), std::string::npos) << log;
  EXPECT_NE(log.find("B on the wire"), std::string::npos) << log;
  EXPECT_NE(log.find("[e2e] 2 frames: mean "), std::string::npos) << log;
  for (const char* stem : {"pcd0000", "pcd0001"}) {
    const auto image = out / (std::string(stem) + "r_e2e.png");
    ASSERT_TRUE(fs::exists(image)) << image;
    EXPECT_GT(fs::file_size(image), 10000U);
  }
}
#endif
