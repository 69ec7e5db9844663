// edgegrasp-server: the composition root. Loads the codec operating points and the detector,
// opens the robots' port (TLS 1.3 mutual auth unless --insecure) and the metrics port, and
// drains on SIGTERM/SIGINT: stop accepting, finish in-flight frames, BYE, exit 0.
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>

#include <sys/resource.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "edgegrasp/server/batch/dynamic_batcher.hpp"
#include "edgegrasp/server/infer/backend.hpp"
#include "edgegrasp/server/infer/codec_model.hpp"
#include "edgegrasp/server/infer/pipeline.hpp"
#include "edgegrasp/server/infer/two_stage_detector.hpp"
#include "edgegrasp/server/metrics/http_server.hpp"
#include "edgegrasp/server/metrics/prometheus_text.hpp"
#include "edgegrasp/server/net/server.hpp"
#include "edgegrasp/server/net/tls_config.hpp"

namespace asio = boost::asio;
namespace fs = std::filesystem;
namespace infer = edgegrasp::server::infer;
namespace metrics = edgegrasp::server::metrics;
namespace net = edgegrasp::server::net;
namespace protocol = edgegrasp::protocol;

namespace {

// The defaults live in SessionLimits and BatcherOptions alone; the options below start from them.
const net::SessionLimits kDefaults;
const edgegrasp::server::batch::BatcherOptions kBatchDefaults;

int ms(std::chrono::milliseconds d) {
  return static_cast<int>(d.count());
}

const char* policy_name(net::DevicePolicy p) {
  return p == net::DevicePolicy::kRefuseNew ? "refuse-new" : "replace-oldest";
}

struct Options {
  std::string host = "0.0.0.0";
  std::uint16_t port = 7443;
  std::string metrics_host = "127.0.0.1";
  std::uint16_t metrics_port = 9464;
  std::string probe_host;  // empty: no probe-only listener
  std::uint16_t probe_port = 9465;
  std::string ca, cert, key, allowlist;
  std::string tls_keylog;  // empty: no key log
  bool insecure = false;
  std::string backend = "torch";
  std::vector<std::string> codecs;  // MODEL=DECODER, MODEL a v1 .egm or a v2 .egc
  std::string detector_dir;
  int threads = 0;
  std::size_t io_threads = 2;
  std::size_t workers = 1;
  std::size_t max_batch = kBatchDefaults.max_batch;
  int max_delay_ms =
      ms(std::chrono::duration_cast<std::chrono::milliseconds>(kBatchDefaults.max_delay));
  int max_queue_ms = 1000;
  std::size_t max_connections = kDefaults.max_connections;
  std::size_t max_pending = kDefaults.max_pending;
  std::size_t max_pending_per_source = kDefaults.max_pending_per_source;
  std::size_t max_sessions_per_device = kDefaults.max_sessions_per_device;
  std::string device_session_policy = policy_name(kDefaults.device_policy);
  int handshake_timeout_ms = ms(kDefaults.handshake_timeout);
  int idle_timeout_ms = ms(kDefaults.idle_timeout);
  int drain_timeout_ms = ms(kDefaults.drain_timeout);
  std::uint32_t max_payload = kDefaults.max_payload;
  std::vector<std::string> warmup_sizes = {"320x240"};
  std::string log_level = "info";
  std::string port_file;  // writes "PORT METRICS_PORT" once listening (tests use port 0)
};

std::string graph_ext(const std::string& backend) {
  return backend == "opencv" ? ".onnx" : ".pt";
}

// Every connection the limits admit needs a descriptor, plus the listeners, the model files and
// the libraries' own (the reserve). Raises the soft limit toward the hard one when it is short;
// when even the hard limit is short, shrinks the budgets to fit and says so (systemd:
// LimitNOFILE=), so the budgets refuse connections before the kernel's EMFILE does.
net::SessionLimits fit_descriptors(const net::SessionLimits& limits) {
  constexpr rlim_t kReserve = 64;
  const rlim_t needed = net::connection_descriptors(limits) + kReserve;
  rlimit rl{};
  if (::getrlimit(RLIMIT_NOFILE, &rl) != 0) return limits;
  if (rl.rlim_cur < needed) {
    const rlim_t want = rl.rlim_max == RLIM_INFINITY ? needed : std::min(needed, rl.rlim_max);
    const rlim_t before = rl.rlim_cur;
    rl.rlim_cur = want;
    if (::setrlimit(RLIMIT_NOFILE, &rl) != 0) {
      spdlog::warn("descriptors: cannot raise the limit from {}: {}", before, std::strerror(errno));
      rl.rlim_cur = before;
    } else {
      spdlog::info("descriptors: soft limit raised from {} to {}", before, want);
    }
  }
  if (rl.rlim_cur >= needed) return limits;
  const auto available =
      rl.rlim_cur > kReserve ? static_cast<std::size_t>(rl.rlim_cur - kReserve) : std::size_t{2};
  const auto fitted = net::fit_to_descriptors(limits, available);
  spdlog::warn(
      "descriptors: limit {} is below the {} that --max-connections {} + --max-pending {} need; "
      "serving with --max-connections {} --max-pending {} --max-pending-per-source {}",
      rl.rlim_cur, needed, limits.max_connections, limits.max_pending, fitted.max_connections,
      fitted.max_pending, fitted.max_pending_per_source);
  return fitted;
}

std::pair<int, int> parse_size(const std::string& text) {  // "WxH"
  int w = 0;
  int h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || w <= 0 || h <= 0 || w > 3840 || h > 2160 || !in.eof())
    throw std::runtime_error("--warmup-size wants WxH (at most 3840x2160), got " + text);
  return {w, h};
}

void configure_logging(const Options& o) {
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
}

void check_transport(const Options& o) {
  if (o.insecure) {
    spdlog::warn(
        "--insecure: the robots' port is PLAINTEXT with no authentication; latents, "
        "images and grasps travel readable and forgeable. Tests only.");
  } else if (o.ca.empty() || o.cert.empty() || o.key.empty()) {
    throw std::runtime_error("TLS needs --ca, --cert and --key (or --insecure for tests)");
  }
  if (!o.tls_keylog.empty()) {
    spdlog::warn(
        "--tls-keylog {}: every robot's TLS session secrets are written to this file; whoever "
        "has it decrypts the traffic. Debugging only.",
        o.tls_keylog);
  }
}

// The codec operating points and the detector: one backend instance per decoder plus one for the
// detector, all owned here for the life of the process.
struct Models {
  std::vector<std::unique_ptr<infer::Backend>> backends;
  std::map<std::uint64_t, infer::Codec> codecs;
  net::ModelCatalog catalog;  // what HELLO is checked against
  std::unique_ptr<infer::TwoStageDetector> detector;
};

// Each --codec pairs an operating point's edge model with its decoder graph: a v1 model file
// (.egm) or a v2 codec bundle (.egc), told apart by the file's magic; both kinds may be held at
// once, and each robot's frames are decoded with the layout of the model its HELLO named.
void load_codecs(const Options& o, Models& models) {
  for (const auto& pair : o.codecs) {
    const auto eq = pair.find('=');
    if (eq == std::string::npos)
      throw std::runtime_error("--codec wants MODEL=DECODER (MODEL an .egm or .egc), got " + pair);
    auto model = infer::load_codec_model(pair.substr(0, eq));
    if (models.codecs.contains(model.model_id)) {
      throw std::runtime_error(
          fmt::format("--codec {}: model {:#018x} is already loaded", pair, model.model_id));
    }
    infer::BackendOptions bo;
    bo.kind = o.backend;
    bo.threads = o.threads;
    bo.graphs[static_cast<std::size_t>(infer::Graph::kDecoder)] = {
        pair.substr(eq + 1), {"latent"}, {"rgb"}};
    models.backends.push_back(infer::make_backend(bo));
    models.catalog.add(model.model_id, {model.latent_channels, model.downsample,
                                        static_cast<std::uint8_t>(model.version)});
    spdlog::info("codec {:#018x} ({}{}): {} latent channels, f = {}{}, decoder {}", model.model_id,
                 infer::to_string(model.version),
                 model.version == infer::CodecVersion::kV2 ? " bundle, integer hyper-decoder"
                                                           : " model file",
                 model.latent_channels, model.downsample,
                 model.version == infer::CodecVersion::kV2
                     ? fmt::format(", step {:.6g}", model.latent_step)
                     : std::string(),
                 pair.substr(eq + 1));
    models.codecs.emplace(model.model_id,
                          infer::Codec{std::move(model), models.backends.back().get()});
  }
}

void load_detector(const Options& o, Models& models) {
  if (o.detector_dir.empty()) throw std::runtime_error("--detector-dir is required");
  const fs::path dd(o.detector_dir);
  infer::BackendOptions det;
  det.kind = o.backend;
  det.threads = o.threads;
  const auto ext = graph_ext(o.backend);
  det.graphs[static_cast<std::size_t>(infer::Graph::kBackbone)] = {
      (dd / ("backbone_rpn" + ext)).string(), {"image"}, {"features", "rpn_logits", "rpn_deltas"}};
  det.graphs[static_cast<std::size_t>(infer::Graph::kRoiHead)] = {
      (dd / ("roi_head" + ext)).string(), {"pooled"}, {"cls_logits", "bbox_deltas"}};
  models.backends.push_back(infer::make_backend(det));
  models.detector = std::make_unique<infer::TwoStageDetector>(
      *models.backends.back(), edgegrasp::detect::load_params(dd / "detector.cfg"));
  spdlog::info("detector from {} on backend {}", o.detector_dir, o.backend);
}

Models load_models(const Options& o) {
  Models models;
  load_codecs(o, models);
  load_detector(o, models);
  return models;
}

edgegrasp::server::batch::BatcherOptions batching_options(const Options& o) {
  edgegrasp::server::batch::BatcherOptions batching;
  batching.max_batch = o.max_batch;
  batching.max_delay = std::chrono::milliseconds(o.max_delay_ms);
  batching.workers = o.workers;
  batching.max_queue = std::chrono::milliseconds(o.max_queue_ms);
  return batching;
}

net::ServerConfig server_config(const Options& o, const Models& models) {
  net::ServerConfig cfg;
  cfg.limits.max_connections = o.max_connections;
  cfg.limits.max_pending = o.max_pending;
  cfg.limits.max_pending_per_source = o.max_pending_per_source;
  cfg.limits.max_sessions_per_device = o.max_sessions_per_device;
  cfg.limits.device_policy = o.device_session_policy == policy_name(net::DevicePolicy::kRefuseNew)
                                 ? net::DevicePolicy::kRefuseNew
                                 : net::DevicePolicy::kReplaceOldest;
  cfg.limits.handshake_timeout = std::chrono::milliseconds(o.handshake_timeout_ms);
  cfg.limits.idle_timeout = std::chrono::milliseconds(o.idle_timeout_ms);
  cfg.limits.drain_timeout = std::chrono::milliseconds(o.drain_timeout_ms);
  cfg.limits.max_payload = o.max_payload;
  cfg.schemes =
      protocol::scheme_bit(protocol::Scheme::kJpeg) | protocol::scheme_bit(protocol::Scheme::kRaw);
  if (!models.codecs.empty()) cfg.schemes |= protocol::scheme_bit(protocol::Scheme::kLatent);
  cfg.models = models.catalog;
  if (!o.allowlist.empty()) {
    cfg.allowlist = net::Allowlist::load(o.allowlist);
    spdlog::info("allowlist {}: {} devices", o.allowlist, cfg.allowlist->size());
  } else if (!o.insecure) {
    spdlog::warn("no --allowlist: every device with a certificate from the CA may connect");
  }
  cfg.limits = fit_descriptors(cfg.limits);
  return cfg;
}

std::vector<std::pair<int, int>> warmup_sizes(const Options& o) {
  std::vector<std::pair<int, int>> sizes;
  for (const auto& text : o.warmup_sizes) sizes.push_back(parse_size(text));
  return sizes;
}

// "PORT METRICS_PORT [PROBE_PORT]", written atomically (tests start the server on port 0).
void write_port_file(const std::string& path, std::uint16_t port, std::uint16_t metrics_port,
                     std::optional<std::uint16_t> probe_port) {
  const auto tmp = path + ".tmp";
  std::ofstream(tmp) << port << " " << metrics_port << (probe_port ? " " : "")
                     << (probe_port ? std::to_string(*probe_port) : "") << "\n";
  fs::rename(tmp, path);
}

int run(const Options& o) {
  configure_logging(o);
  check_transport(o);
  Models models = load_models(o);
  metrics::ServerMetrics server_metrics;
  infer::Pipeline pipeline(batching_options(o), models.codecs, *models.detector, server_metrics);
  const net::ServerConfig cfg = server_config(o, models);
  const auto sizes = warmup_sizes(o);

  std::atomic<bool> ready{false};
  std::atomic<bool> stopping{false};
  asio::io_context io;
  auto work = asio::make_work_guard(io);
  std::optional<asio::ssl::context> tls;
  if (!o.insecure) tls.emplace(net::make_server_tls_context({o.ca, o.cert, o.key, o.tls_keylog}));
  net::Server server(io, cfg, tls ? &*tls : nullptr, pipeline, server_metrics);
  server.listen({asio::ip::make_address(o.host), o.port});
  const auto is_ready = [&ready] { return ready.load(); };
  metrics::HttpServer http(
      io, {asio::ip::make_address(o.metrics_host), o.metrics_port},
      {[&server_metrics] { return metrics::render_prometheus(server_metrics); }, is_ready});
  // Probes only (no /metrics, whose labels name devices): for a kubelet or a balancer that must
  // reach the pod while /metrics stays on loopback.
  std::optional<metrics::HttpServer> probes;
  if (!o.probe_host.empty()) {
    probes.emplace(io, asio::ip::tcp::endpoint{asio::ip::make_address(o.probe_host), o.probe_port},
                   metrics::HttpServer::Handlers{{}, is_ready});
  }
  http.start();
  if (probes) probes->start();

  // SIGTERM/SIGINT: stop accepting, /readyz 503, let every session drain, then let run() return.
  asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int sig) {
    if (ec) return;
    spdlog::info("signal {}: draining (no new connections, finishing in-flight frames)", sig);
    stopping = true;
    ready = false;
    server.drain([&] {
      spdlog::info("all sessions drained");
      http.stop();
      if (probes) probes->stop();
      work.reset();
    });
  });

  std::vector<std::thread> threads;
  for (std::size_t i = 1; i < std::max<std::size_t>(1, o.io_threads); ++i) {
    threads.emplace_back([&io] { io.run(); });
  }
  // /healthz answers from here on; /readyz and the robots' port wait for the warm-up: the first
  // inference at a shape pays for allocation and kernel selection (about 1 s on CPU), which a
  // robot's first frame must not.
  try {
    const auto warm = pipeline.warm_up(sizes);
    spdlog::info("warm-up: {} image sizes through {} codecs and the detector in {:.0f} ms",
                 sizes.size(), models.codecs.size(), warm.count() * 1e3);
  } catch (...) {
    io.stop();
    for (auto& t : threads) t.join();
    throw;
  }
  if (!stopping) {
    server.start();
    ready = true;
  }
  spdlog::info("listening on {}:{} ({}), metrics on {}:{}{}", o.host, server.port(),
               o.insecure ? "plaintext" : "TLS 1.3, mutual auth", o.metrics_host, http.port(),
               probes ? fmt::format(", probes on {}:{}", o.probe_host, probes->port()) : "");
  if (!o.port_file.empty()) {
    write_port_file(o.port_file, server.port(), http.port(),
                    probes ? std::optional<std::uint16_t>(probes->port()) : std::nullopt);
  }

  io.run();
  for (auto& t : threads) t.join();
  pipeline.stop();
  spdlog::info("stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"edgegrasp-server: decodes latents and detects grasps for robots over TLS 1.3"};
  Options o;
  app.set_config("--config", "", "INI/TOML file with any of these options (long names)");
  app.add_option("--host", o.host, "address of the robots' port")->capture_default_str();
  app.add_option("--port", o.port, "robots' port (0 = any free one)")->capture_default_str();
  app.add_option("--metrics-host", o.metrics_host, "address of /metrics, /healthz, /readyz")
      ->capture_default_str();
  app.add_option("--metrics-port", o.metrics_port, "metrics port (0 = any)")->capture_default_str();
  app.add_option("--probe-host", o.probe_host,
                 "address of a second listener with /healthz and /readyz only (default: none)");
  app.add_option("--probe-port", o.probe_port, "probe port (0 = any)")->capture_default_str();
  app.add_option("--ca", o.ca, "deployment CA (PEM) that signs device certificates");
  app.add_option("--cert", o.cert, "server certificate chain (PEM)");
  app.add_option("--key", o.key, "server private key (PEM)");
  app.add_option("--tls-keylog", o.tls_keylog,
                 "append TLS session secrets here (SSLKEYLOGFILE format, for Wireshark); "
                 "debugging only");
  app.add_option("--allowlist", o.allowlist, "device ids allowed to connect, one per line");
  app.add_flag("--insecure", o.insecure, "plaintext, no authentication (tests only)");
  app.add_option("--backend", o.backend, "torch (TorchScript) or opencv (ONNX)")
      ->check(CLI::IsMember({"torch", "opencv"}))
      ->capture_default_str();
  app.add_option("--codec", o.codecs,
                 "an operating point: MODEL=DECODER(.pt|.onnx), MODEL a v1 edge model (.egm) "
                 "or a v2 codec bundle (.egc); repeatable, v1 and v2 together");
  app.add_option("--detector-dir", o.detector_dir,
                 "folder with backbone_rpn, roi_head (.pt/.onnx) and detector.cfg");
  app.add_option("--threads", o.threads, "intra-op threads per inference (0 = library default)");
  app.add_option("--io-threads", o.io_threads, "I/O threads")->capture_default_str();
  app.add_option("--workers", o.workers, "inference worker threads")->capture_default_str();
  app.add_option("--max-batch", o.max_batch, "largest inference batch")->capture_default_str();
  app.add_option("--max-delay-ms", o.max_delay_ms, "longest wait for a fuller batch")
      ->capture_default_str();
  app.add_option("--max-queue-ms", o.max_queue_ms,
                 "a frame waiting longer than this is dropped unrun (staleness; 0 = never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-connections", o.max_connections, "established sessions (after HELLO)")
      ->capture_default_str();
  app.add_option("--max-pending", o.max_pending,
                 "connections still in TLS handshake or HELLO; when full the oldest is closed")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-pending-per-source", o.max_pending_per_source,
                 "pending connections one source address may hold")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-sessions-per-device", o.max_sessions_per_device,
                 "sessions one device id may hold (0 = no limit)")
      ->capture_default_str();
  app.add_option("--device-session-policy", o.device_session_policy,
                 "a device at its limit: replace-oldest session or refuse-new HELLO")
      ->check(CLI::IsMember({"replace-oldest", "refuse-new"}))
      ->capture_default_str();
  app.add_option("--handshake-timeout-ms", o.handshake_timeout_ms,
                 "accept to HELLO accepted (TLS handshake and HELLO)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--idle-timeout-ms", o.idle_timeout_ms)->capture_default_str();
  app.add_option("--drain-timeout-ms", o.drain_timeout_ms)->capture_default_str();
  app.add_option("--max-payload", o.max_payload, "bytes")
      ->check(CLI::Range(1u, 16u * 1024u * 1024u))
      ->capture_default_str();
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  app.add_option("--warmup-size", o.warmup_sizes,
                 "WxH image sizes to run every model at before /readyz says ready; repeatable")
      ->capture_default_str();
  app.add_option("--port-file", o.port_file,
                 "write 'PORT METRICS_PORT [PROBE_PORT]' here once ready");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
