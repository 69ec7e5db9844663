#include "edgegrasp/edge_fw/app/edge_loop.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <numbers>
#include <string_view>
#include <thread>

#include "edgegrasp/edge_fw/calib/arm_message.hpp"
#include "edgegrasp/edge_fw/offload/decision_json.hpp"

namespace edgegrasp::edge_fw::app {

namespace {

using Clock = std::chrono::steady_clock;

double ms(std::chrono::nanoseconds d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

std::uint64_t to_us(hal::TimePoint t) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count());
}

// A JSON string literal of `text` (quotes, backslashes and control characters escaped).
std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

const char* gripper_outcome(hal::GripperResult r) {
  switch (r) {
    case hal::GripperResult::kAccepted:
      return "executed";
    case hal::GripperResult::kStale:
      return "gripper_refused_stale";
    case hal::GripperResult::kNotReady:
      return "gripper_not_ready";
    case hal::GripperResult::kBusy:
      return "gripper_busy";
    case hal::GripperResult::kInvalidArgument:
      return "gripper_refused_argument";
  }
  return "gripper_refused";
}

// One event line, flushed at once: a supervisor tailing the log sees it when it happens.
void log_event(std::FILE* log, std::string_view kind, const std::string& fields) {
  std::fprintf(log, "{\"event\":%s%s%s}\n", quoted(kind).c_str(), fields.empty() ? "" : ",",
               fields.c_str());
  std::fflush(log);
}

calib::GraspPx to_px(const protocol::Grasp& g) {
  return {static_cast<double>(g.cx), static_cast<double>(g.cy), static_cast<double>(g.width),
          static_cast<double>(g.height), static_cast<double>(g.angle)};
}

}  // namespace

EdgeLoop::EdgeLoop(LoopConfig config, hal::Camera& camera,
                   std::vector<std::unique_ptr<FrameEncoder>> encoders,
                   std::unique_ptr<LocalDetector> local, offload::Selector selector,
                   link::RobotLink* link, GripperPort gripper,
                   const calib::Calibration& calibration, std::FILE* log, std::FILE* arm_messages)
    : config_(std::move(config)),
      camera_(camera),
      encoders_(std::move(encoders)),
      local_(std::move(local)),
      selector_(std::move(selector)),
      link_(link),
      gripper_(std::move(gripper)),
      calibration_(calibration),
      log_(log),
      arm_(arm_messages),
      rgb_(camera.format().frame_bytes()) {
  in_flight_.reserve(config_.depth + 4);
  local_answer_.kind = link::LinkEvent::Kind::kGrasps;
}

LoopTotals EdgeLoop::run(const std::atomic<bool>& stop) {
  const auto period = config_.fps > 0 ? std::chrono::duration_cast<hal::Duration>(
                                            std::chrono::duration<double>(1.0 / config_.fps))
                                      : hal::Duration::zero();
  // Until the first HELLO_ACK the network options are not usable (LOCAL is).
  selector_.set_link_up(linked());
  while (!stop.load()) {
    // The link's news first (connected, answers, write completions), every iteration: a loop
    // that can always run another frame (LOCAL needs no answer) must still hear that the link
    // came up.
    if (link_ != nullptr) {
      while (auto e = link_->next_event(std::chrono::milliseconds(0))) on_event(*e);
    }
    auto now = hal::TimePoint(Clock::now().time_since_epoch());
    if (gripper_.poll) gripper_.poll(now);
    const bool done = config_.max_frames != 0 && finished_ >= config_.max_frames;
    if (config_.burst > 0 && burst_left_ == 0 && in_flight_.empty()) {
      ++burst_;
      burst_left_ = config_.burst;
    }
    const bool room = config_.burst > 0 ? burst_left_ > 0 : in_flight_.size() < config_.depth;
    const bool may_send =
        !done && !camera_ended_ && (linked() || local_ != nullptr) && room &&
        (config_.max_frames == 0 || finished_ + in_flight_.size() < config_.max_frames) &&
        now >= next_capture_;
    if (may_send) {
      // A burst is captured back to back; the rate limit paces bursts, not their frames.
      // Keep the cadence unless more than a period late (then restart it from now).
      if (config_.burst == 0 || burst_left_ == config_.burst) {
        next_capture_ = (now > next_capture_ + period ? now : next_capture_) + period;
      }
      if (capture_and_send()) {
        if (burst_left_ > 0) --burst_left_;
        continue;  // look for the next frame before waiting
      }
    }
    if ((done || camera_ended_) && in_flight_.empty()) break;
    // Short waits keep the gripper's driver polled (it needs <= heartbeat/2 = 50 ms).
    if (link_ == nullptr) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } else if (auto e = link_->next_event(std::chrono::milliseconds(5))) {
      on_event(*e);
    }
    expire(hal::TimePoint(Clock::now().time_since_epoch()));
  }
  if (link_ != nullptr) totals_.stale_after_reconnect = link_->stats().stale_answers;
  return totals_;
}

bool EdgeLoop::capture_and_send() {
  InFlight f;
  const auto t0 = Clock::now();
  const auto result = camera_.capture(rgb_, f.info);
  if (result == hal::CameraResult::kEndOfStream) {
    camera_ended_ = true;
    return false;
  }
  if (result != hal::CameraResult::kOk) {
    ++totals_.camera_errors;
    return false;
  }
  ++totals_.captured;
  const auto t1 = Clock::now();
  f.capture_ms = ms(t1 - t0);
  f.decision = selector_.decide(f.info.timestamp);
  f.burst = burst_;
  if (f.decision.chosen().scheme == offload::Scheme::kLocal) return detect_locally(f, t1);
  if (!linked()) return false;  // only LOCAL runs while the link is down
  auto& encoder = *encoders_[f.decision.option];
  if (const auto encoded = encoder.encode(rgb_, to_us(f.info.timestamp), frame_); !encoded) {
    ++totals_.encode_errors;
    log_event(log_, "encode_error",
              "\"option\":" + quoted(encoder.name()) +
                  ",\"error\":" + quoted(encoded.error().describe()));
    selector_.set_available(f.decision.option, false);
    return false;
  }
  stretch(t1);
  f.encode_ms = ms(Clock::now() - t1);
  f.payload_bytes = frame_.data.size();
  // By reference: the link copies the bytes into one of its send slots, allocating nothing.
  const auto id = link_->send(frame_);
  if (!id) return false;  // the link went down between the check and the send
  f.id = *id;
  ++totals_.sent;
  in_flight_.push_back(std::move(f));
  return true;
}

// LOCAL: the detector runs here, on this frame; its grasps go through the same selection,
// calibration and gripper path as a server's answer (frame and seq 0: nothing went on the wire).
bool EdgeLoop::detect_locally(InFlight& f, std::chrono::steady_clock::time_point start) {
  std::string error;
  if (!local_->detect(rgb_, local_answer_.grasps.grasps, error)) {
    ++totals_.encode_errors;
    log_event(log_, "local_error", "\"error\":" + quoted(error));
    selector_.set_available(f.decision.option, false);
    return false;
  }
  stretch(start);
  const auto end = Clock::now();
  f.encode_ms = ms(end - start);
  ++totals_.local;
  local_answer_.at = end;
  local_answer_.seq = 0;
  local_answer_.epoch = 0;
  local_answer_.grasps.queue_us = 0;
  local_answer_.grasps.decode_us = 0;
  local_answer_.grasps.detect_us = 0;
  on_answer(f, local_answer_);
  ++finished_;
  return true;
}

void EdgeLoop::stretch(std::chrono::steady_clock::time_point start) const {
  if (config_.compute_scale <= 1.0) return;
  const auto took = Clock::now() - start;
  std::this_thread::sleep_for(
      std::chrono::duration_cast<Clock::duration>(took * (config_.compute_scale - 1.0)));
}

void EdgeLoop::on_event(const link::LinkEvent& e) {
  using K = link::LinkEvent::Kind;
  const auto now = hal::TimePoint(e.at.time_since_epoch());
  const auto find = [this](link::FrameId id) {
    return std::find_if(in_flight_.begin(), in_flight_.end(),
                        [id](const InFlight& f) { return f.id == id; });
  };
  switch (e.kind) {
    case K::kConnected:
      selector_.set_link_up(true);
      log_event(log_, "connected",
                "\"epoch\":" + std::to_string(e.epoch) +
                    ",\"max_payload\":" + std::to_string(e.ack.max_payload));
      break;
    case K::kDisconnected:
      selector_.set_link_up(false);
      // Frames of the lost connection are never answered: forget them, act on none.
      for (const auto& f : in_flight_) log_frame(f, "lost", nullptr, nullptr, nullptr, 0.0);
      totals_.dropped += in_flight_.size();
      finished_ += in_flight_.size();
      in_flight_.clear();
      log_event(log_, "disconnected",
                "\"epoch\":" + std::to_string(e.epoch) + ",\"why\":" + quoted(e.detail));
      break;
    case K::kWritten: {
      const auto it = find(e.frame);
      if (it == in_flight_.end()) break;
      it->written = true;
      it->wire_bytes = e.bytes;
      it->write_ms = ms(e.write_time);
      selector_.on_write_complete(now, it->decision.option, {e.bytes, e.write_time, 0, false});
      if (e.tcp) {
        selector_.on_tcp_info(now, {static_cast<double>(e.tcp->delivery_rate_bps) / 8.0,
                                    e.tcp->app_limited, std::chrono::microseconds(e.tcp->rtt_us)});
      }
      break;
    }
    case K::kDropped: {
      const auto it = find(e.frame);
      if (it == in_flight_.end()) break;
      log_frame(*it, "dropped", nullptr, nullptr, nullptr, 0.0);
      ++totals_.dropped;
      ++finished_;
      in_flight_.erase(it);
      break;
    }
    case K::kGrasps: {
      const auto it = find(e.frame);
      if (it == in_flight_.end()) break;
      on_answer(*it, e);
      ++finished_;
      in_flight_.erase(it);
      break;
    }
    case K::kRtt:
      selector_.on_rtt(now, e.rtt);
      break;
    case K::kServerError:
      log_event(log_, "server_error", "\"error\":" + quoted(e.detail));
      break;
    case K::kConnectFailed:
      log_event(log_, "connect_failed",
                "\"attempt\":" + std::to_string(e.attempt) + ",\"retry_in_ms\":" +
                    std::to_string(
                        std::chrono::duration_cast<std::chrono::milliseconds>(e.retry_in).count()) +
                    ",\"t_us\":" + std::to_string(to_us(now)) + ",\"why\":" + quoted(e.detail));
      break;
  }
}

void EdgeLoop::on_answer(InFlight& f, const link::LinkEvent& e) {
  ++totals_.answered;
  const auto now = hal::TimePoint(e.at.time_since_epoch());
  const auto age = now - f.info.timestamp;
  const auto& g = e.grasps;
  offload::FrameResult result;
  result.bytes_sent = f.wire_bytes;
  result.edge_compute = std::chrono::duration_cast<hal::Duration>(
      std::chrono::duration<double, std::milli>(f.encode_ms));
  result.server_compute =
      std::chrono::microseconds(std::uint64_t{g.queue_us} + g.decode_us + g.detect_us);
  result.latency = age;
  selector_.on_frame_result(now, f.decision, result);

  std::optional<calib::GraspPose> chosen_pose;
  const OpeningMm opening = [&](const protocol::Grasp& grasp) -> std::optional<double> {
    auto pose = calib::to_grasp_pose(to_px(grasp), calibration_, config_.grasp);
    if (!pose) return std::nullopt;
    return pose.value().opening_mm;
  };
  const Selection s = select_grasp(g.grasps, age, config_.limits, opening);
  const char* outcome = "refused";
  if (s.index) {
    auto pose = calib::to_grasp_pose(to_px(g.grasps[*s.index]), calibration_, config_.grasp);
    chosen_pose = pose.value();
    if (arm_ != nullptr) {
      calib::ArmGraspMessage m;
      m.frame_seq = e.seq;
      m.capture_time_us = to_us(f.info.timestamp);
      m.pose = *chosen_pose;
      std::fprintf(arm_, "%s\n", calib::to_json_line(m).c_str());
      std::fflush(arm_);
    }
    outcome = "decided";
    if (config_.execute && gripper_.gripper != nullptr) {
      const auto r = gripper_.gripper->open(
          calib::gripper_open_width_m(*chosen_pose, config_.clearance_mm), f.info.timestamp);
      outcome = gripper_outcome(r);
    }
  }
  if (std::string_view(outcome) == "executed") {
    ++totals_.executed;
  } else if (!s.index) {
    ++totals_.refused;
  }
  log_frame(f, outcome, &e, &s, chosen_pose ? &*chosen_pose : nullptr, ms(age));
}

void EdgeLoop::expire(hal::TimePoint now) {
  for (auto it = in_flight_.begin(); it != in_flight_.end();) {
    if (now - it->info.timestamp > config_.answer_timeout) {
      log_frame(*it, "timed_out", nullptr, nullptr, nullptr, ms(now - it->info.timestamp));
      ++totals_.timed_out;
      ++finished_;
      it = in_flight_.erase(it);
    } else {
      ++it;
    }
  }
}

void EdgeLoop::log_frame(const InFlight& f, const char* outcome, const link::LinkEvent* answer,
                         const Selection* selection, const calib::GraspPose* pose,
                         double total_ms) {
  const auto& chosen = f.decision.chosen();
  std::fprintf(log_,
               "{\"event\":\"frame\",\"frame\":%" PRIu64 ",\"camera_seq\":%" PRIu64
               ",\"outcome\":\"%s\",\"option\":\"%.*s\",\"scheme\":\"%.*s\",\"probe\":%s,"
               "\"bytes\":%zu,\"wire_bytes\":%zu,\"capture_ms\":%.3f,\"encode_ms\":%.3f,"
               "\"write_ms\":%.3f,\"burst\":%" PRIu64 ",\"t_capture_us\":%" PRIu64
               ",\"t_log_us\":%" PRIu64,
               f.id, f.info.sequence, outcome, static_cast<int>(chosen.name.size()),
               chosen.name.data(), static_cast<int>(to_string(chosen.scheme).size()),
               to_string(chosen.scheme).data(), f.decision.probe ? "true" : "false",
               f.payload_bytes, f.wire_bytes, f.capture_ms, f.encode_ms, f.write_ms, f.burst,
               to_us(f.info.timestamp), to_us(hal::TimePoint(Clock::now().time_since_epoch())));
  if (answer != nullptr) {
    const auto& g = answer->grasps;
    std::fprintf(log_,
                 ",\"seq\":%u,\"epoch\":%" PRIu64
                 ",\"server\":{\"queue_ms\":%.3f,\"decode_ms\":%.3f,\"detect_ms\":%.3f},"
                 "\"grasps\":%zu",
                 answer->seq, static_cast<std::uint64_t>(answer->epoch), g.queue_us / 1000.0,
                 g.decode_us / 1000.0, g.detect_us / 1000.0, g.grasps.size());
    if (!g.grasps.empty()) {
      const auto& b = g.grasps.front();
      std::fprintf(log_,
                   ",\"best_px\":{\"cx\":%.2f,\"cy\":%.2f,\"width\":%.2f,\"height\":%.2f,"
                   "\"angle\":%.4f,\"score\":%.4f}",
                   static_cast<double>(b.cx), static_cast<double>(b.cy),
                   static_cast<double>(b.width), static_cast<double>(b.height),
                   static_cast<double>(b.angle), static_cast<double>(b.score));
    }
  }
  if (total_ms > 0) std::fprintf(log_, ",\"total_ms\":%.3f", total_ms);
  if (selection != nullptr) {
    if (selection->index && pose != nullptr) {
      const auto& g = answer->grasps.grasps[*selection->index];
      std::fprintf(log_,
                   ",\"grasp\":{\"index\":%zu,\"px\":{\"cx\":%.2f,\"cy\":%.2f,\"width\":%.2f,"
                   "\"height\":%.2f,\"angle\":%.4f,\"score\":%.4f},\"opening_mm\":%.2f,"
                   "\"position_mm\":[%.2f,%.2f,%.2f],\"yaw_deg\":%.2f}",
                   *selection->index, static_cast<double>(g.cx), static_cast<double>(g.cy),
                   static_cast<double>(g.width), static_cast<double>(g.height),
                   static_cast<double>(g.angle), static_cast<double>(g.score), pose->opening_mm,
                   pose->position_mm.x(), pose->position_mm.y(), pose->position_mm.z(),
                   pose->yaw_rad * 180.0 / std::numbers::pi);
    } else {
      const auto why = to_string(selection->refusal);
      std::fprintf(log_, ",\"refusal\":\"%.*s\"", static_cast<int>(why.size()), why.data());
    }
  }
  std::fprintf(log_, ",\"decision\":%s}\n", offload::decision_json(f.decision).c_str());
  std::fflush(log_);
}

}  // namespace edgegrasp::edge_fw::app
