// edgegrasp-demo-client: the robot's side of `make demo` until the full edge application exists.
// For each scene of a Cornell-format folder: the edge firmware's int8 encoder and rANS coder turn
// the image into a latent bitstream, which goes to edgegrasp-server over TLS 1.3 (mutual auth);
// the grasps that come back are printed (with bytes, latency and the rectangle metric against the
// scene's ground truth) and drawn (red = gripper opening, blue = plates) into --out.
//
//   edgegrasp-demo-client --port P --ca CA --cert DEV.crt --key DEV.key --device robot-1
//       --egm models/codec/encoder_1.egm --scenes demo/scenes --out build/demo/out
//
// Exit status: 0 when every frame was answered, 1 on a usage error, 2 when something failed.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "draw_grasp.hpp"
#include "edgegrasp/detect/rect_metric.hpp"
#include "edgegrasp/edge_fw/codec/latent_coder.hpp"
#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/int8/model/encoder.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/link/connection.hpp"
#include "grasp_dataset.hpp"

namespace fs = std::filesystem;
namespace ep = edgegrasp::protocol;
namespace el = edgegrasp::link;
namespace det = edgegrasp::detect;
namespace efw = edgegrasp::edge_fw;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::string ca, cert, key, device = "robot-1";
  std::string egm, scenes, out;
  int height = 240, width = 320;
  int draw = 5;
  unsigned threads = 1;
  std::string label;
};

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

edgegrasp::int8::model::ModelFile load_edge_model(const std::string& path) {
  auto loaded = edgegrasp::int8::model::load_model_file(path);
  if (!loaded) {
    throw std::runtime_error("model " + path + " refused: " + loaded.error().describe());
  }
  return std::move(loaded).value();
}

// The camera frame as the robot would capture it: RGB at the demo's size (centre-cropped to the
// aspect ratio, then resized, when a scene has another size).
cv::Mat load_rgb(const fs::path& path, int height, int width) {
  cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("cannot read image " + path.string());
  if (bgr.rows != height || bgr.cols != width) {
    const double s =
        std::max(static_cast<double>(height) / bgr.rows, static_cast<double>(width) / bgr.cols);
    cv::resize(bgr, bgr, cv::Size(), s, s, cv::INTER_AREA);
    bgr = bgr(cv::Rect((bgr.cols - width) / 2, (bgr.rows - height) / 2, width, height)).clone();
  }
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

det::Grasp to_detect(const ep::Grasp& g) {
  return {g.cx, g.cy, g.width, g.height, g.angle, g.score, 0};
}

// Waits for the GRASPS that answer `seq`; other messages (PONG) are skipped. An ERROR, a BYE or a
// closed connection is a failure.
ep::Grasps await_grasps(el::Connection& client, std::uint32_t seq) {
  for (;;) {
    auto env = client.receive();
    if (!env) throw std::runtime_error("the server closed the connection");
    if (auto* g = std::get_if<ep::Grasps>(&env->message)) {
      if (g->frame_seq == seq) return std::move(*g);
      continue;  // an answer to an older frame (cannot happen in this closed loop)
    }
    if (auto* e = std::get_if<ep::Error>(&env->message)) {
      throw std::runtime_error(
          fmt::format("server error {}: {}", static_cast<int>(e->code), e->text));
    }
    if (std::holds_alternative<ep::Bye>(env->message)) throw std::runtime_error("server said BYE");
  }
}

struct Totals {
  int frames = 0, top1 = 0, objects = 0, objects_correct = 0;
  std::size_t bytes = 0;
  double encode_ms = 0, rtt_ms = 0;
};

int run(const Options& o) {
  const auto model = load_edge_model(o.egm);
  auto encoder = edgegrasp::int8::model::Encoder::create(
      model, o.height, o.width, edgegrasp::int8::kernels::best_isa(), {.threads = o.threads});
  if (!encoder) throw std::runtime_error("cannot plan the encoder: " + encoder.error().describe());
  const auto shape = encoder->latent_shape();
  const auto scenes = det::tools::load_cornell_folder(o.scenes);
  if (!o.out.empty()) fs::create_directories(o.out);

  el::ConnectionOptions copt;
  copt.host = o.host;
  copt.port = o.port;
  copt.tls = el::TlsFiles{o.ca, o.cert, o.key, ""};
  copt.timeout = std::chrono::milliseconds(20000);
  el::Connection client(copt);
  ep::Hello hello;
  hello.device_id = o.device;
  efw::codec::announce_latent(model, hello);
  const auto ack = client.hello(hello);
  if (ack.status != ep::ErrorCode::kOk) throw std::runtime_error("HELLO refused: " + ack.reason);

  const std::size_t raw_bytes =
      static_cast<std::size_t>(o.height) * static_cast<std::size_t>(o.width) * 3;
  const std::string tag = o.label.empty() ? fs::path(o.egm).stem().string() : o.label;
  fmt::print("[{}] {} as {}: model {:016x}, latent {}x{}x{} (step {:.3g}), raw frame {} B\n", tag,
             o.egm, o.device, hello.model_id, shape.c, shape.h, shape.w,
             static_cast<double>(model.latent_step()), raw_bytes);
  std::vector<std::uint8_t> stream(efw::codec::max_bitstream_bytes(
      static_cast<std::size_t>(shape.c) * static_cast<std::size_t>(shape.h) *
      static_cast<std::size_t>(shape.w)));
  Totals t;
  for (const auto& scene : scenes) {
    const cv::Mat rgb = load_rgb(scene.image_path, o.height, o.width);
    const auto t_capture = Clock::now();
    const auto latent = encoder->run({rgb.data, raw_bytes});
    if (!latent) throw std::runtime_error("cannot encode: " + latent.error().describe());
    const auto coded = efw::codec::encode_latent(*latent, model.tables, stream);
    if (coded.error != edgegrasp::entropy::Error::kOk) {
      throw std::runtime_error("entropy coding failed: " +
                               std::string(edgegrasp::entropy::to_string(coded.error)));
    }
    const double encode_ms = ms_since(t_capture);
    const auto capture_us = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(t_capture.time_since_epoch())
            .count());
    auto frame = efw::codec::latent_frame(model, shape, o.height, o.width,
                                          std::span(stream).first(coded.bytes), capture_us);
    const auto t_send = Clock::now();
    const auto seq = client.send(std::move(frame));
    const auto answer = await_grasps(client, seq);
    const double rtt_ms = ms_since(t_send);

    std::vector<det::Grasp> grasps;
    for (const auto& g : answer.grasps) grasps.push_back(to_detect(g));
    const bool top1 = det::image_top1_correct(grasps, scene.truths);
    const auto per_object = det::per_object_correct(grasps, scene.truths);
    fmt::print(
        "[{}] {}: {} B on the wire ({:.3f} % of raw, {:.3f} bpp), encode {:.1f} ms, "
        "round trip {:.1f} ms (server: queue {:.1f}, decode {:.1f}, detect {:.1f} ms), "
        "{} grasps, top-1 {}, per-object {}/{}\n",
        tag, scene.name, coded.bytes,
        100.0 * static_cast<double>(coded.bytes) / static_cast<double>(raw_bytes),
        8.0 * static_cast<double>(coded.bytes) / (o.height * o.width), encode_ms, rtt_ms,
        answer.queue_us / 1000.0, answer.decode_us / 1000.0, answer.detect_us / 1000.0,
        answer.grasps.size(), top1 ? "correct" : "wrong", per_object.correct, per_object.objects);
    if (!answer.grasps.empty()) {
      const auto& b = answer.grasps.front();
      fmt::print(
          "[{}]     best grasp: centre ({:.1f}, {:.1f}) px, opening {:.1f} px, plate {:.1f} "
          "px, angle {:.1f} deg, score {:.3f}\n",
          tag, static_cast<double>(b.cx), static_cast<double>(b.cy), static_cast<double>(b.width),
          static_cast<double>(b.height), static_cast<double>(b.angle) * 180.0 / std::numbers::pi,
          static_cast<double>(b.score));
    }
    if (!o.out.empty()) {
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      const auto n = std::min<std::size_t>(static_cast<std::size_t>(std::max(o.draw, 0)),
                                           answer.grasps.size());
      for (std::size_t i = n; i-- > 0;) det::tools::draw_grasp(bgr, answer.grasps[i]);
      const auto path =
          fs::path(o.out) / (fs::path(scene.name).stem().string() + "_" + tag + ".png");
      if (!cv::imwrite(path.string(), bgr))
        throw std::runtime_error("cannot write " + path.string());
    }
    ++t.frames;
    t.top1 += top1 ? 1 : 0;
    t.objects += per_object.objects;
    t.objects_correct += per_object.correct;
    t.bytes += coded.bytes;
    t.encode_ms += encode_ms;
    t.rtt_ms += rtt_ms;
  }
  client.send(ep::Bye{});
  for (;;) {  // the server finishes, answers BYE and closes
    auto env = client.receive();
    if (!env || std::holds_alternative<ep::Bye>(env->message)) break;
  }
  const double n = std::max(t.frames, 1);
  fmt::print(
      "[{}] {} frames: mean {:.0f} B/frame ({:.3f} % of raw), encode {:.1f} ms, round trip "
      "{:.1f} ms; top-1 {}/{}, per-object {}/{}{}\n",
      tag, t.frames, static_cast<double>(t.bytes) / n,
      100.0 * static_cast<double>(t.bytes) / n / static_cast<double>(raw_bytes), t.encode_ms / n,
      t.rtt_ms / n, t.top1, t.frames, t.objects_correct, t.objects,
      o.out.empty() ? "" : ", images in " + o.out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"edgegrasp-demo-client: encode scenes on the edge, get grasps from the server"};
  app.add_option("--host", o.host)->capture_default_str();
  app.add_option("--port", o.port)->required();
  app.add_option("--ca", o.ca, "deployment CA (PEM)")->required()->check(CLI::ExistingFile);
  app.add_option("--cert", o.cert, "this device's certificate")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--key", o.key, "this device's key")->required()->check(CLI::ExistingFile);
  app.add_option("--device", o.device, "device id (must match the certificate)")
      ->capture_default_str();
  app.add_option("--egm", o.egm, "edge model file")->required()->check(CLI::ExistingFile);
  app.add_option("--scenes", o.scenes, "Cornell-format folder (pcd*r.png + pcd*cpos.txt)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", o.out, "write the annotated images here");
  app.add_option("--height", o.height)->capture_default_str()->check(CLI::Range(16, 4096));
  app.add_option("--width", o.width)->capture_default_str()->check(CLI::Range(16, 4096));
  app.add_option("--draw", o.draw, "grasps drawn per image")->capture_default_str();
  app.add_option("--threads", o.threads, "encoder threads")
      ->capture_default_str()
      ->check(CLI::Range(1U, edgegrasp::int8::model::Encoder::kMaxThreads));
  app.add_option("--label", o.label, "tag of the printed lines and image names (default: model)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    fmt::print(stderr, "edgegrasp-demo-client: {}\n", e.what());
    return 2;
  }
}
