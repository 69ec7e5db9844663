#include "edgegrasp/ros_core/edge_client.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "edgegrasp/edge_fw/app/frame_encoder.hpp"
#include "edgegrasp/edge_fw/app/grasp_selector.hpp"
#include "edgegrasp/edge_fw/calib/calibration_json.hpp"
#include "edgegrasp/edge_fw/calib/grasp_pose.hpp"
#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/int8/model/model_loader.hpp"
#include "edgegrasp/link/robot_link.hpp"

namespace edgegrasp::ros_core {

namespace app = edge_fw::app;
namespace calib = edge_fw::calib;
using SteadyClock = std::chrono::steady_clock;

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kAnswered:
      return "answered";
    case Outcome::kDropped:
      return "dropped";
    case Outcome::kLost:
      return "lost";
    case Outcome::kTimedOut:
      return "timed_out";
  }
  return "unknown";
}

namespace {

double ms(SteadyClock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

calib::GraspPx to_px(const protocol::Grasp& g) {
  return {static_cast<double>(g.cx), static_cast<double>(g.cy), static_cast<double>(g.width),
          static_cast<double>(g.height), static_cast<double>(g.angle)};
}

}  // namespace

struct EdgeClient::Impl {
  struct InFlight {
    link::FrameId id = 0;
    std::uint64_t token = 0;
    SteadyClock::time_point submitted{};
    std::size_t payload_bytes = 0;
    double encode_ms = 0;
    int width = 0, height = 0;
  };

  EdgeClientConfig config;
  link::LinkOptions link_options;
  app::SelectorLimits limits;
  calib::GraspOptions grasp;
  std::optional<int8::model::ModelFile> model;    // LATENT only; the encoder refers to it
  std::optional<calib::Calibration> calibration;  // as loaded
  std::optional<calib::Calibration> at_size;      // scaled to the encoders' image size
  std::unique_ptr<app::FrameEncoder> encoder;
  std::string name;           // the scheme's name before the first image plans an encoder
  int width = 0, height = 0;  // what `encoder` and `at_size` are planned for
  std::unique_ptr<link::RobotLink> robot_link;
  protocol::Frame frame;
  std::vector<InFlight> in_flight;

  bool plan(int w, int h, std::string& error) {
    if (encoder && w == width && h == height) return true;
    encoder.reset();
    if (config.scheme == "latent" || config.scheme == "jpeg") {
      auto made = config.scheme == "latent"
                      ? app::make_latent_encoder(*model, name, h, w, config.threads)
                      : app::make_jpeg_encoder(h, w, config.jpeg_quality);
      if (!made) {
        error = made.error().describe();
        return false;
      }
      encoder = std::move(made).value();
    } else {
      encoder = app::make_raw_encoder(h, w);
    }
    width = w;
    height = h;
    at_size.reset();
    if (calibration) {
      auto scaled = calib::at_resolution(*calibration, w, h);
      if (!scaled) {
        error = "calibration does not fit " + std::to_string(w) + "x" + std::to_string(h) +
                " images: " + scaled.error().describe();
        encoder.reset();
        return false;
      }
      at_size = scaled.value();
    }
    return true;
  }

  void answer(InFlight& f, const link::LinkEvent& e,
              const std::function<void(const FrameResult&)>& on_result) {
    FrameResult r;
    r.token = f.token;
    r.outcome = Outcome::kAnswered;
    r.scheme = name;
    r.payload_bytes = f.payload_bytes;
    r.encode_ms = f.encode_ms;
    r.total_ms = ms(e.at - f.submitted);
    const auto& gs = e.grasps;
    r.queue_ms = gs.queue_us / 1000.0;
    r.decode_ms = gs.decode_us / 1000.0;
    r.detect_ms = gs.detect_us / 1000.0;
    calib::GraspOptions go = grasp;
    go.image_width = f.width;
    go.image_height = f.height;
    const bool calibrated = at_size.has_value() && f.width == width && f.height == height;
    std::vector<std::optional<calib::GraspPose>> poses;
    poses.reserve(gs.grasps.size());
    for (const auto& g : gs.grasps) {
      r.grasps.push_back({g.cx,
                          g.cy,
                          g.width,
                          g.height,
                          g.angle,
                          g.score,
                          g.object_id,
                          {g.object.x0, g.object.y0, g.object.x1, g.object.y1}});
      if (!calibrated) {
        poses.emplace_back();
        continue;
      }
      auto pose = calib::to_grasp_pose(to_px(g), *at_size, go);
      poses.push_back(pose ? std::optional<calib::GraspPose>(pose.value()) : std::nullopt);
    }
    // Without a calibration the selector judges the opening in pixels (score and age still hold).
    const auto* grasps_begin = gs.grasps.data();
    const app::OpeningMm opening = [&](const protocol::Grasp& g) -> std::optional<double> {
      if (!calibrated) return static_cast<double>(g.width);
      const auto i = static_cast<std::size_t>(&g - grasps_begin);
      if (i < poses.size() && poses[i]) return poses[i]->opening_mm;
      return std::nullopt;
    };
    app::SelectorLimits lim = limits;
    if (!calibrated) {
      lim.min_opening_mm = 0;
      lim.max_opening_mm = 1e9;
    }
    const auto sel = app::select_grasp(gs.grasps, e.at - f.submitted, lim, opening);
    r.selected = sel.index ? static_cast<int>(*sel.index) : -1;
    if (!sel.index) r.refusal = std::string(app::to_string(sel.refusal));
    for (const auto& p : poses) {
      if (!p) {
        r.poses.emplace_back();
        continue;
      }
      BasePose b;
      const Eigen::Quaterniond q(p->orientation);
      const Eigen::Vector3d plate = p->orientation.col(1);
      b.position_mm = {p->position_mm.x(), p->position_mm.y(), p->position_mm.z()};
      b.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
      b.closing_axis = {p->closing_axis.x(), p->closing_axis.y(), p->closing_axis.z()};
      b.plate_axis = {plate.x(), plate.y(), plate.z()};
      b.opening_mm = p->opening_mm;
      b.plate_mm = p->plate_mm;
      b.yaw_rad = p->yaw_rad;
      b.height_above_table_mm = p->height_above_table_mm;
      r.poses.push_back(b);
    }
    on_result(r);
  }

  void finish(InFlight& f, Outcome outcome, SteadyClock::time_point now,
              const std::function<void(const FrameResult&)>& on_result) {
    FrameResult r;
    r.token = f.token;
    r.outcome = outcome;
    r.scheme = name;
    r.payload_bytes = f.payload_bytes;
    r.encode_ms = f.encode_ms;
    r.total_ms = ms(now - f.submitted);
    r.refusal = to_string(outcome);
    on_result(r);
  }
};

EdgeClient::EdgeClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EdgeClient::~EdgeClient() = default;

std::unique_ptr<EdgeClient> EdgeClient::create(const EdgeClientConfig& config, std::string& error) {
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  const auto& c = impl->config;
  auto& lo = impl->link_options;
  lo.host = c.host;
  lo.port = c.port;
  lo.server_name = c.server_name;
  if (!c.insecure) {
    if (c.ca.empty() || c.cert.empty() || c.key.empty()) {
      error = "the CA, certificate and key are required (or insecure)";
      return nullptr;
    }
    lo.tls = link::TlsFiles{c.ca, c.cert, c.key, ""};
  }
  lo.hello.device_id = c.device;
  impl->limits.min_score = c.min_score;
  impl->limits.min_opening_mm = c.min_opening_mm;
  impl->limits.max_opening_mm = c.max_opening_mm;
  impl->limits.max_age = std::chrono::milliseconds(c.max_age_ms);
  impl->grasp.grasp_height_mm = c.grasp_height_mm;
  if (c.scheme != "latent" && c.scheme != "jpeg" && c.scheme != "raw") {
    error = "unknown scheme '" + c.scheme + "' (latent, jpeg, raw)";
    return nullptr;
  }
  if (c.device.empty()) {
    error = "no device id";
    return nullptr;
  }
  auto& hello = lo.hello;
  hello.schemes = 0;
  if (c.scheme == "latent") {
    const std::string egm = c.models + "/encoder_" + std::to_string(c.point) + ".egm";
    auto loaded = int8::model::load_model_file(egm);
    if (!loaded) {
      error = "model " + egm + " refused: " + loaded.error().describe();
      return nullptr;
    }
    impl->model = std::move(loaded).value();
    edge_fw::codec::announce_latent(*impl->model, hello);
    impl->name = "latent" + std::to_string(c.point);
  } else if (c.scheme == "jpeg") {
    if (!app::have_jpeg()) {
      error = "this build of the edge library has no libturbojpeg (no JPEG scheme)";
      return nullptr;
    }
    if (c.jpeg_quality < 1 || c.jpeg_quality > 100) {
      error = "jpeg quality must be 1..100";
      return nullptr;
    }
    hello.schemes = protocol::scheme_bit(protocol::Scheme::kJpeg);
    impl->name = "jpeg" + std::to_string(c.jpeg_quality);
  } else {
    hello.schemes = protocol::scheme_bit(protocol::Scheme::kRaw);
    impl->name = "raw";
  }
  if (!c.calibration.empty()) {
    auto cal = calib::load_calibration(c.calibration);
    if (!cal) {
      error = "calibration " + c.calibration + ": " + cal.error().describe();
      return nullptr;
    }
    impl->calibration = cal.value();
  }
  impl->config.max_in_flight = std::max<std::size_t>(c.max_in_flight, 1);
  lo.max_queued_frames = std::max(lo.max_queued_frames, impl->config.max_in_flight);
  try {
    impl->robot_link = std::make_unique<link::RobotLink>(lo);
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
  return std::unique_ptr<EdgeClient>(new EdgeClient(std::move(impl)));
}

SubmitStatus EdgeClient::submit(const std::uint8_t* data, std::size_t bytes, int width, int height,
                                std::uint64_t token, std::string& error) {
  auto& d = *impl_;
  const std::span<const std::uint8_t> rgb(data, bytes);
  if (!d.robot_link->connected()) return SubmitStatus::kNotConnected;
  if (d.in_flight.size() >= d.config.max_in_flight) return SubmitStatus::kBusy;
  if (width <= 0 || height <= 0 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3U) {
    error = "the image is not packed RGB of its size";
    return SubmitStatus::kEncodeError;
  }
  if (!d.plan(width, height, error)) return SubmitStatus::kEncodeError;
  Impl::InFlight f;
  f.token = token;
  f.submitted = SteadyClock::now();
  f.width = width;
  f.height = height;
  const auto capture_us = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(f.submitted.time_since_epoch())
          .count());
  if (const auto encoded = d.encoder->encode(rgb, capture_us, d.frame); !encoded) {
    error = encoded.error().describe();
    return SubmitStatus::kEncodeError;
  }
  f.encode_ms = ms(SteadyClock::now() - f.submitted);
  f.payload_bytes = d.frame.data.size();
  const auto id = d.robot_link->send(d.frame);
  if (!id) return SubmitStatus::kNotConnected;
  f.id = *id;
  d.in_flight.push_back(f);
  return SubmitStatus::kSent;
}

void EdgeClient::poll(int timeout_ms, const std::function<void(const FrameResult&)>& on_result) {
  auto& d = *impl_;
  const auto timeout = std::chrono::milliseconds(timeout_ms);
  using K = link::LinkEvent::Kind;
  const auto deadline = SteadyClock::now() + timeout;
  auto wait = timeout;
  for (;;) {
    auto e = d.robot_link->next_event(wait);
    if (e) {
      const auto it = std::find_if(d.in_flight.begin(), d.in_flight.end(),
                                   [&](const Impl::InFlight& f) { return f.id == e->frame; });
      switch (e->kind) {
        case K::kGrasps:
          if (it != d.in_flight.end()) {
            auto f = *it;
            d.in_flight.erase(it);
            d.answer(f, *e, on_result);
          }
          break;
        case K::kDropped:
          if (it != d.in_flight.end()) {
            auto f = *it;
            d.in_flight.erase(it);
            d.finish(f, Outcome::kDropped, e->at, on_result);
          }
          break;
        case K::kDisconnected: {
          auto lost = std::move(d.in_flight);
          d.in_flight.clear();
          for (auto& f : lost) d.finish(f, Outcome::kLost, e->at, on_result);
          break;
        }
        default:
          break;
      }
    }
    const auto now = SteadyClock::now();
    for (auto it = d.in_flight.begin(); it != d.in_flight.end();) {
      if (now - it->submitted > std::chrono::milliseconds(d.config.answer_timeout_ms)) {
        auto f = *it;
        it = d.in_flight.erase(it);
        d.finish(f, Outcome::kTimedOut, now, on_result);
      } else {
        ++it;
      }
    }
    if (!e || now >= deadline) return;
    wait = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
  }
}

bool EdgeClient::connected() const {
  return impl_->robot_link->connected();
}
bool EdgeClient::has_calibration() const {
  return impl_->calibration.has_value();
}
std::size_t EdgeClient::in_flight() const {
  return impl_->in_flight.size();
}
const std::string& EdgeClient::scheme_name() const {
  return impl_->name;
}
void EdgeClient::close(int drain_ms) {
  impl_->robot_link->close(std::chrono::milliseconds(drain_ms));
}

}  // namespace edgegrasp::ros_core
