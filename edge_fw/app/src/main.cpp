// edgegrasp-edge: the robot's application. Camera -> scheme (AUTO or fixed) -> encoder -> TLS
// link -> grasps -> selector -> calibration -> CANopen gripper; one JSON line per frame on the
// log, one pose message per executed grasp for the arm controller.
//
//   edgegrasp-edge --config /etc/edgegrasp/edge.ini
//   edgegrasp-edge --port 7443 --ca ca.crt --cert robot-1.crt --key robot-1.key
//       --device robot-1 --models models/codec --point 1 --scheme auto --camera synthetic
//       --gripper sim --calibration edge_fw/app/config/sim_camera.json --frames 40
//   (codec v2: --model models/codec_v2/codec_1.egc, or --models models/codec_v2 --point 1)
//
// Schemes: latent, jpeg, raw (over the link), local (the detector on this board: no link), auto
// (AUTO picks among every one this build has; local where it has OpenCV DNN and --detector-dir).
//
// SIGTERM/SIGINT: the loop stops, the link says BYE (answers in flight are still taken for up
// to --drain-ms, never acted on), the gripper is stopped (quick stop) and left enabled, exit 0.
// Exit status: 0 done, 1 usage or configuration error, 2 a run-time failure.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "edgegrasp/edge_fw/app/edge_loop.hpp"
#include "edgegrasp/edge_fw/app/frame_encoder.hpp"
#include "edgegrasp/edge_fw/app/gripper_runner.hpp"
#include "edgegrasp/edge_fw/app/latent_model.hpp"
#include "edgegrasp/edge_fw/app/local_detector.hpp"
#include "edgegrasp/edge_fw/calib/calibration_json.hpp"
#include "edgegrasp/edge_fw/offload/selector.hpp"
#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/linux/socketcan_bus.hpp"
#include "edgegrasp/hal/linux/v4l2_camera.hpp"
#include "edgegrasp/hal/sim/file_camera.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"
#include "edgegrasp/hal/sim/scene_camera.hpp"

namespace app = edgegrasp::edge_fw::app;
namespace calib = edgegrasp::edge_fw::calib;
namespace offload = edgegrasp::edge_fw::offload;
namespace hal = edgegrasp::hal;
namespace elink = edgegrasp::link;
namespace proto = edgegrasp::protocol;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

struct Options {
  std::string host = "127.0.0.1";
  std::uint16_t port = 7443;  // the server's default robots' port
  std::string ca, cert, key, server_name = "localhost", device = "robot-1";
  std::string tls_keylog;  // empty: no key log
  bool insecure = false;
  std::string models = "models/codec";
  std::string model;                             // empty: latent_model_path(models, point)
  std::string detector_dir = "models/detector";  // LOCAL: backbone_rpn.onnx, roi_head.onnx
  int point = 1;
  std::string scheme = "auto";
  std::vector<int> jpeg_qualities{75};
  double jpeg_accuracy = -1;   // < 0: the original image's (unmeasured: see the README)
  std::string accuracy_table;  // models/codec/grasp_accuracy/results.json
  double accuracy_margin = 0.02;
  std::string camera = "synthetic";
  bool camera_loop = false;
  std::uint64_t seed = 4242;
  std::string objects = "1-5";
  int width = 320, height = 240;
  std::string gripper = "sim";
  int node = 10;
  double object_mm = 0;
  std::string calibration;
  double grasp_height_mm = 0;
  double clearance_mm = 5;
  double min_score = 0.5;
  int max_age_ms = 500;
  int answer_timeout_ms = 3000;
  std::uint32_t depth = 2;
  std::uint32_t burst = 0;
  double fps = 0;
  std::uint64_t frames = 0;
  unsigned threads = 1;
  int drain_ms = 1000;
  std::string log = "-", arm_out;
  bool dry_run = false;
  double compute_scale = 1.0;
};

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Mean image-wise top-1 (fraction) of a row over the accuracy table's held-out sets.
std::optional<double> table_accuracy(const nlohmann::json& table, const std::string& row) {
  double sum = 0;
  int n = 0;
  for (const auto& [name, set] : table.at("sets").items()) {
    const auto& rows = set.at("rows");
    if (!rows.contains(row)) continue;
    sum += rows.at(row).at("top1").get<double>() / 100.0;
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

std::unique_ptr<hal::Camera> open_camera(const Options& o, const hal::Clock& clock) {
  std::string error;
  if (o.camera == "synthetic") {
    edgegrasp::sim::SceneConfig sc;
    sc.width = o.width;
    sc.height = o.height;
    if (!edgegrasp::sim::parse_object_range(o.objects, sc)) {
      throw std::runtime_error("--objects wants A-B (e.g. 1-5), got '" + o.objects + "'");
    }
    return std::make_unique<hal::sim::SceneCamera>(sc, o.seed, clock);
  }
  if (o.camera.rfind("file:", 0) == 0) {
    auto cam = hal::sim::FileCamera::open(o.camera.substr(5), clock, o.camera_loop, error);
    if (!cam) throw std::runtime_error("camera " + o.camera + ": " + error);
    return cam;
  }
  if (o.camera.rfind("v4l2:", 0) == 0) {
    hal::linuxhal::V4l2Options vo;
    vo.width = static_cast<std::uint32_t>(o.width);
    vo.height = static_cast<std::uint32_t>(o.height);
    auto cam = hal::linuxhal::V4l2Camera::open(o.camera.substr(5), vo, clock, error);
    if (!cam) throw std::runtime_error("camera " + o.camera + ": " + error);
    return cam;
  }
  throw std::runtime_error("unknown camera '" + o.camera + "' (synthetic, file:PATH, v4l2:DEV)");
}

// The gripper and what runs it: SocketCAN to a real node, or an in-process emulator on the
// in-memory bus (where the kernel has no CAN), or none.
struct GripperRig {
  std::unique_ptr<hal::CanBus> bus;
  std::unique_ptr<hal::sim::MemoryCanNetwork> network;
  std::unique_ptr<hal::CanBus> emulator_port;
  std::unique_ptr<hal::emulator::GripperNode> emulator;
  std::unique_ptr<hal::canopen::GripperDriver> driver;
};

GripperRig open_gripper(const Options& o, const hal::Clock& clock, std::FILE* log) {
  GripperRig rig;
  if (o.gripper == "none") return rig;
  hal::canopen::GripperConfig config;
  config.node_id = static_cast<std::uint8_t>(o.node);
  // The driver's own freshness gate is the loop's: one age limit from capture to command.
  config.max_command_age = std::chrono::milliseconds(o.max_age_ms);
  if (o.gripper == "sim") {
    rig.network = std::make_unique<hal::sim::MemoryCanNetwork>(clock);
    rig.emulator_port = rig.network->attach();
    hal::emulator::NodeConfig nc;
    nc.node_id = config.node_id;
    nc.limits = {0, static_cast<std::int32_t>(config.max_width_m * config.counts_per_m)};
    nc.object_position = static_cast<std::int32_t>(o.object_mm * 1000.0);
    rig.emulator = std::make_unique<hal::emulator::GripperNode>(*rig.emulator_port, nc);
    rig.emulator->boot(clock.now());
    rig.bus = rig.network->attach();
    std::fprintf(log,
                 "{\"event\":\"gripper\",\"backend\":\"in-memory bus with an in-process "
                 "emulator (no SocketCAN here)\",\"node\":%d}\n",
                 o.node);
  } else if (o.gripper.rfind("can:", 0) == 0) {
    std::string error;
    auto bus = hal::linuxhal::SocketCanBus::open(o.gripper.substr(4), error);
    if (!bus) throw std::runtime_error("gripper " + o.gripper + ": " + error);
    rig.bus = std::move(bus);
    std::fprintf(log,
                 "{\"event\":\"gripper\",\"backend\":\"socketcan\",\"iface\":\"%s\",\"node\":%d}\n",
                 o.gripper.substr(4).c_str(), o.node);
  } else {
    throw std::runtime_error("unknown gripper '" + o.gripper + "' (sim, can:IFACE, none)");
  }
  rig.driver = std::make_unique<hal::canopen::GripperDriver>(*rig.bus, clock, config);
  if (rig.driver->start() != hal::canopen::Error::kNone) {
    throw std::runtime_error("gripper bring-up could not start");
  }
  return rig;
}

int run(const Options& o) {
  std::FILE* log = stdout;
  if (o.log != "-") {
    log = std::fopen(o.log.c_str(), "w");
    if (log == nullptr) throw std::runtime_error("cannot write the log " + o.log);
  }
  std::FILE* arm = nullptr;
  if (!o.arm_out.empty()) {
    arm = std::fopen(o.arm_out.c_str(), "w");
    if (arm == nullptr) throw std::runtime_error("cannot write " + o.arm_out);
  }
  hal::SteadyClock clock;

  // The codec point this connection announces (HELLO names one model): a v1 encoder file or a
  // v2 bundle (.egc), which selects the v2 LATENT stream.
  const std::string path = o.model.empty() ? app::latent_model_path(o.models, o.point) : o.model;
  auto loaded = app::LatentModel::load(path);
  if (!loaded) {
    throw std::runtime_error("model " + path + " refused: " + loaded.error().describe());
  }
  const app::LatentModel& model = *loaded;

  auto calibration = calib::load_calibration(o.calibration);
  if (!calibration) {
    throw std::runtime_error("calibration " + o.calibration + ": " +
                             calibration.error().describe());
  }
  auto at_size = calib::at_resolution(calibration.value(), o.width, o.height);
  if (!at_size) throw std::runtime_error("calibration: " + at_size.error().describe());

  // Options AUTO picks among, with their measured accuracies.
  nlohmann::json table;
  if (!o.accuracy_table.empty()) table = nlohmann::json::parse(read_file(o.accuracy_table));
  const auto acc = [&](const std::string& row, double fallback) {
    if (table.is_null()) return fallback;
    return table_accuracy(table, row).value_or(fallback);
  };
  const double original = acc("original", 1.0);
  std::vector<offload::OptionSpec> specs;
  std::vector<std::unique_ptr<app::FrameEncoder>> encoders;
  std::string error;
  const bool all = o.scheme == "auto";
  if (all || o.scheme == "latent") {
    auto made =
        model.make_encoder((model.is_v2() ? "latent-v2-" : "latent") + std::to_string(o.point),
                           o.height, o.width, o.threads);
    if (!made) throw std::runtime_error("encoder: " + made.error().describe());
    auto e = std::move(made).value();
    specs.push_back({e->name(), offload::Scheme::kLatent,
                     acc("point" + std::to_string(o.point), original), 3000.0,
                     std::chrono::milliseconds(30), std::chrono::milliseconds(25)});
    encoders.push_back(std::move(e));
  }
  if ((all && app::have_jpeg()) || o.scheme == "jpeg") {
    for (int q : o.jpeg_qualities) {
      auto made = app::make_jpeg_encoder(o.height, o.width, q);
      if (!made) throw std::runtime_error(made.error().describe());
      auto e = std::move(made).value();
      specs.push_back({"jpeg" + std::to_string(q), offload::Scheme::kJpeg,
                       o.jpeg_accuracy >= 0 ? o.jpeg_accuracy : original, 15000.0,
                       std::chrono::milliseconds(5), std::chrono::milliseconds(20)});
      encoders.push_back(std::move(e));
    }
  }
  if (all || o.scheme == "raw") {
    specs.push_back({"raw", offload::Scheme::kRaw, original,
                     static_cast<double>(o.width) * o.height * 3, std::chrono::milliseconds(1),
                     std::chrono::milliseconds(20)});
    encoders.push_back(app::make_raw_encoder(o.height, o.width));
  }
  std::unique_ptr<app::LocalDetector> local;
  if (o.scheme == "local") {
    local = app::make_local_detector(o.detector_dir, o.height, o.width, static_cast<int>(o.threads),
                                     error);
    if (!local) throw std::runtime_error(error);
  } else if (all) {
    // AUTO offers LOCAL where it can run; where not, the log says why (local_unavailable).
    auto offered = app::local_option_for_auto(o.detector_dir, o.height, o.width,
                                              static_cast<int>(o.threads), log);
    if (offered) local = std::move(offered).value();
  }
  if (local) {
    // The detector on the captured image: the original image's accuracy.
    specs.push_back({local->name(), offload::Scheme::kLocal, original, 0.0,
                     std::chrono::milliseconds(300), std::chrono::milliseconds(0)});
    encoders.push_back(nullptr);
  }
  if (encoders.empty()) throw std::runtime_error("unknown scheme '" + o.scheme + "'");
  offload::SelectorConfig sc;
  sc.accuracy_margin = o.accuracy_margin;
  auto selector = offload::Selector::create(sc, specs, original, &error);
  if (!selector) throw std::runtime_error("offload: " + error);

  auto camera = open_camera(o, clock);
  if (camera->format().width != static_cast<std::uint32_t>(o.width) ||
      camera->format().height != static_cast<std::uint32_t>(o.height)) {
    throw std::runtime_error("camera delivers " + std::to_string(camera->format().width) + "x" +
                             std::to_string(camera->format().height) +
                             ", the loop is planned for " + std::to_string(o.width) + "x" +
                             std::to_string(o.height));
  }
  auto rig = open_gripper(o, clock, log);

  const bool networked =
      std::any_of(encoders.begin(), encoders.end(), [](const auto& e) { return e != nullptr; });
  elink::LinkOptions lo;
  lo.host = o.host;
  lo.port = o.port;
  lo.server_name = o.server_name;
  if (!o.insecure) lo.tls = elink::TlsFiles{o.ca, o.cert, o.key, o.tls_keylog};
  if (!o.tls_keylog.empty()) {
    std::fprintf(stderr,
                 "edgegrasp-edge: WARNING: --tls-keylog %s: this robot's TLS session secrets are "
                 "written to that file; whoever has it decrypts the traffic. Debugging only.\n",
                 o.tls_keylog.c_str());
  }
  lo.hello.device_id = o.device;
  // HELLO offers exactly the schemes the configured encoders put on the wire.
  for (const auto& e : encoders) {
    if (e) lo.hello.schemes |= proto::scheme_bit(e->scheme());
  }
  if ((lo.hello.schemes & proto::scheme_bit(proto::Scheme::kLatent)) != 0U) {
    model.announce(lo.hello);
  }
  // A burst is sent whole: the link must not drop its older frames as superseded.
  lo.max_queued_frames = std::max<std::size_t>(lo.max_queued_frames, o.burst);
  // LOCAL alone needs no server: no link is opened.
  std::optional<elink::RobotLink> robot_link;
  if (networked) robot_link.emplace(lo);

  app::LoopConfig lc;
  lc.depth = o.depth;
  lc.burst = o.burst;
  lc.fps = o.fps;
  lc.max_frames = o.frames;
  lc.limits.min_score = o.min_score;
  lc.limits.max_age = std::chrono::milliseconds(o.max_age_ms);
  lc.answer_timeout = std::chrono::milliseconds(o.answer_timeout_ms);
  if (rig.driver) {
    const auto& gc = rig.driver->config();
    lc.limits.min_opening_mm = std::max(lc.limits.min_opening_mm, gc.min_width_m * 1000.0);
    lc.limits.max_opening_mm = gc.max_width_m * 1000.0 - 2.0 * o.clearance_mm;
  }
  lc.grasp.grasp_height_mm = o.grasp_height_mm;
  lc.grasp.image_width = o.width;
  lc.grasp.image_height = o.height;
  lc.clearance_mm = o.clearance_mm;
  lc.execute = !o.dry_run;
  lc.compute_scale = o.compute_scale;
  // The driver (and the in-process emulator) is polled on its own thread every 2 ms, whatever
  // the loop's thread is doing.
  std::optional<app::GripperRunner> runner;
  app::GripperPort port;
  if (rig.driver) {
    runner.emplace(
        *rig.driver,
        [&rig](hal::TimePoint now) {
          if (rig.emulator) rig.emulator->step(now);
          rig.driver->poll(now);
          if (rig.emulator) rig.emulator->step(now);
        },
        clock);
    port.gripper = &*runner;
  }
  app::EdgeLoop loop(lc, *camera, std::move(encoders), std::move(local), std::move(*selector),
                     robot_link ? &*robot_link : nullptr, port, at_size.value(), log, arm);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  const auto totals = loop.run(g_stop);

  // Shutdown: BYE (the server drains), then a quick stop leaves the jaws where they are.
  if (robot_link) robot_link->close(std::chrono::milliseconds(o.drain_ms));
  if (runner) {
    runner->stop();
    // Let the stop frame and its answer pass (the runner keeps polling), then stop polling.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    runner.reset();
  }
  const auto st = robot_link ? robot_link->stats() : elink::LinkStats{};
  std::fprintf(log,
               "{\"event\":\"summary\",\"captured\":%llu,\"sent\":%llu,\"answered\":%llu,"
               "\"executed\":%llu,\"refused\":%llu,\"dropped\":%llu,\"timed_out\":%llu,"
               "\"local\":%llu,\"camera_errors\":%llu,\"encode_errors\":%llu,\"connects\":%llu,"
               "\"stale_answers\":%llu,\"signal\":%s}\n",
               static_cast<unsigned long long>(totals.captured),
               static_cast<unsigned long long>(totals.sent),
               static_cast<unsigned long long>(totals.answered),
               static_cast<unsigned long long>(totals.executed),
               static_cast<unsigned long long>(totals.refused),
               static_cast<unsigned long long>(totals.dropped),
               static_cast<unsigned long long>(totals.timed_out),
               static_cast<unsigned long long>(totals.local),
               static_cast<unsigned long long>(totals.camera_errors),
               static_cast<unsigned long long>(totals.encode_errors),
               static_cast<unsigned long long>(st.connects),
               static_cast<unsigned long long>(st.stale_answers), g_stop ? "true" : "false");
  std::fflush(log);
  if (log != stdout) std::fclose(log);
  if (arm != nullptr) std::fclose(arm);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App cli{"edgegrasp-edge: the robot's camera -> server -> gripper loop"};
  cli.set_config("--config", "", "INI/TOML file with any of these options");
  cli.add_option("--host", o.host)->capture_default_str();
  cli.add_option("--port", o.port)->capture_default_str();
  cli.add_option("--ca", o.ca, "deployment CA (PEM)");
  cli.add_option("--cert", o.cert, "this device's certificate");
  cli.add_option("--key", o.key, "this device's key");
  cli.add_option("--tls-keylog", o.tls_keylog,
                 "append TLS session secrets here (SSLKEYLOGFILE format, for Wireshark); "
                 "debugging only");
  cli.add_option("--server-name", o.server_name, "name the server certificate must carry")
      ->capture_default_str();
  cli.add_option("--device", o.device, "device id (must match the certificate)")
      ->capture_default_str();
  cli.add_flag("--insecure", o.insecure, "plaintext, for a server started --insecure (tests)");
  cli.add_option("--models", o.models,
                 "folder of encoder_N.egm (codec v1) or codec_N.egc (codec v2)")
      ->capture_default_str();
  cli.add_option("--model", o.model,
                 "LATENT model file: an encoder .egm (v1) or a codec bundle .egc (v2); "
                 "default: --models' file for --point");
  cli.add_option("--point", o.point, "codec operating point (HELLO names one)")
      ->capture_default_str();
  cli.add_option("--scheme", o.scheme, "auto, latent, jpeg, raw, local")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "latent", "jpeg", "raw", "local"}));
  cli.add_option("--detector-dir", o.detector_dir,
                 "LOCAL: folder with backbone_rpn.onnx, roi_head.onnx, detector.cfg")
      ->capture_default_str();
  cli.add_option("--jpeg-quality", o.jpeg_qualities, "JPEG qualities AUTO may use")
      ->capture_default_str();
  cli.add_option("--jpeg-accuracy", o.jpeg_accuracy,
                 "grasp accuracy of the JPEG options (default: the original image's)");
  cli.add_option("--accuracy-table", o.accuracy_table,
                 "measured accuracies (models/codec/grasp_accuracy/results.json)");
  cli.add_option("--accuracy-margin", o.accuracy_margin)->capture_default_str();
  cli.add_option("--camera", o.camera, "synthetic, file:PATH (PPM folder), v4l2:/dev/videoN")
      ->capture_default_str();
  cli.add_flag("--camera-loop", o.camera_loop, "file camera: start again after the last image");
  cli.add_option("--seed", o.seed, "synthetic camera: scene seed of frame 0")
      ->capture_default_str();
  cli.add_option("--objects", o.objects, "synthetic camera: objects per scene, e.g. 1-5")
      ->capture_default_str();
  cli.add_option("--width", o.width)->capture_default_str()->check(CLI::Range(16, 4096));
  cli.add_option("--height", o.height)->capture_default_str()->check(CLI::Range(16, 4096));
  cli.add_option("--gripper", o.gripper, "sim, can:IFACE, none")->capture_default_str();
  cli.add_option("--node", o.node, "gripper CANopen node id")->check(CLI::Range(1, 127));
  cli.add_option("--object-mm", o.object_mm, "sim gripper: object width between the jaws");
  cli.add_option("--calibration", o.calibration, "camera/table calibration (JSON)")->required();
  cli.add_option("--grasp-height-mm", o.grasp_height_mm, "plane the jaws close in, above the table")
      ->capture_default_str();
  cli.add_option("--clearance-mm", o.clearance_mm, "added on each jaw")->capture_default_str();
  cli.add_option("--min-score", o.min_score)->capture_default_str();
  cli.add_option("--max-age-ms", o.max_age_ms, "oldest frame a grasp may come from")
      ->capture_default_str();
  cli.add_option("--answer-timeout-ms", o.answer_timeout_ms,
                 "give a frame up when unanswered this long")
      ->capture_default_str()
      ->check(CLI::Range(1, 600000));
  cli.add_option("--depth", o.depth, "frames in flight")
      ->capture_default_str()
      ->check(CLI::Range(1U, 16U));
  cli.add_option("--burst", o.burst, "bursts of N frames back to back (0 = continuous)")
      ->check(CLI::Range(0U, 64U));
  cli.add_option("--fps", o.fps, "capture rate limit (0 = none)")->capture_default_str();
  cli.add_option("--frames", o.frames, "stop after N frames (0 = until SIGTERM)");
  cli.add_option("--threads", o.threads, "encoder threads")->capture_default_str();
  cli.add_option("--drain-ms", o.drain_ms, "wait for answers after BYE")->capture_default_str();
  cli.add_option("--log", o.log, "JSON lines, - = stdout")->capture_default_str();
  cli.add_option("--arm-out", o.arm_out, "write one pose message per executed grasp here");
  cli.add_flag("--dry-run", o.dry_run, "decide and log, never command the gripper");
  cli.add_option("--compute-scale", o.compute_scale,
                 "emulate a board this many times slower: encode and LOCAL detection are "
                 "stretched by waiting (experiments only)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  CLI11_PARSE(cli, argc, argv);
  if (!o.insecure && (o.ca.empty() || o.cert.empty() || o.key.empty())) {
    std::fprintf(stderr, "edgegrasp-edge: --ca, --cert and --key are required (or --insecure)\n");
    return 1;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edgegrasp-edge: %s\n", e.what());
    return 2;
  }
}
