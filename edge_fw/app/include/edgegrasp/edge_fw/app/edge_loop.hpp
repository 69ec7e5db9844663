#pragma once
// The robot's frame loop: camera -> (AUTO picks a scheme) -> encoder -> link -> GRASPS -> grasp
// selector -> calibration (pixels to mm) -> gripper, plus one JSON log line per frame and one
// arm-controller message per executed grasp.
//
// LOCAL (when AUTO or the configuration picks it) runs the detector on this thread instead: no
// bytes leave, the answer is the local detector's, and it needs no link (AUTO falls back to it
// while the link is down).
//
// Overlap: up to `depth` frames are in flight at once. While the link's I/O thread carries frame n
// and waits for its answer, this thread captures and encodes frame n+1, so the network wait and
// the edge compute overlap. Latest frame wins: the link drops a frame still waiting for the socket
// when a newer one is queued, and an answer is only acted on while its frame is fresh.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/app/frame_encoder.hpp"
#include "edgegrasp/edge_fw/app/grasp_selector.hpp"
#include "edgegrasp/edge_fw/app/local_detector.hpp"
#include "edgegrasp/edge_fw/calib/calibration.hpp"
#include "edgegrasp/edge_fw/calib/grasp_pose.hpp"
#include "edgegrasp/edge_fw/offload/selector.hpp"
#include "edgegrasp/hal/camera.hpp"
#include "edgegrasp/hal/gripper.hpp"
#include "edgegrasp/link/robot_link.hpp"

namespace edgegrasp::edge_fw::app {

struct LoopConfig {
  std::uint32_t depth = 2;  // frames in flight (1 = strictly one at a time)
  // > 0: bursts of this many frames captured back to back, the next burst only once every frame
  // of the last one is answered or given up (the source design's batches of 1, 4, 10 frames).
  std::uint32_t burst = 0;
  double fps = 0.0;              // capture rate limit; 0 = as fast as `depth` allows
  std::uint64_t max_frames = 0;  // stop after this many answered or given-up frames; 0 = never
  SelectorLimits limits;
  calib::GraspOptions grasp;  // the plane the jaws close in, approach axis
  double clearance_mm = 5.0;  // added on each jaw to the opening the gripper pre-shapes to
  std::chrono::milliseconds answer_timeout{3000};  // an unanswered frame is given up after this
  bool execute = true;  // false: decide and log, never command the gripper
  // > 1: a weaker board emulated on this one: after each encode or LOCAL detection the loop's
  // thread waits (scale - 1) x the time it took, so edge compute takes `scale` times as long
  // (the shaped-uplink experiment's Cortex-A72; a CFS quota cannot slow millisecond jobs).
  double compute_scale = 1.0;
};

// What the loop drives the gripper through: the hal::Gripper, and optionally a poll that runs its
// driver on the loop's thread every iteration. The application gives a GripperRunner (the driver
// polled on its own thread, gripper_runner.hpp) and no poll: a long encode or LOCAL detection
// then never delays the driver's supervision.
struct GripperPort {
  hal::Gripper* gripper = nullptr;  // nullptr: no gripper (dry run)
  std::function<void(hal::TimePoint)> poll;
};

struct LoopTotals {
  std::uint64_t captured = 0, sent = 0, answered = 0, dropped = 0, timed_out = 0;
  std::uint64_t executed = 0, refused = 0, camera_errors = 0, encode_errors = 0;
  std::uint64_t stale_after_reconnect = 0;
  std::uint64_t local = 0;  // frames detected on the device (LOCAL)
};

class EdgeLoop {
 public:
  // `encoders[i]` serves offload option i; the option of scheme LOCAL has no encoder (nullptr)
  // and is served by `local`, which is nullptr when no option is LOCAL. `link` is nullptr when
  // every option is LOCAL. Everything referenced must outlive the loop.
  EdgeLoop(LoopConfig config, hal::Camera& camera,
           std::vector<std::unique_ptr<FrameEncoder>> encoders,
           std::unique_ptr<LocalDetector> local, offload::Selector selector, link::RobotLink* link,
           GripperPort gripper, const calib::Calibration& calibration, std::FILE* log,
           std::FILE* arm_messages);

  // Runs until `stop` is set, the camera ends, or max_frames are done. Returns the totals.
  LoopTotals run(const std::atomic<bool>& stop);

 private:
  struct InFlight {
    link::FrameId id = 0;
    offload::Decision decision;
    hal::FrameInfo info;
    double capture_ms = 0, encode_ms = 0;
    std::uint64_t burst = 0;        // the burst it belongs to (burst mode)
    std::size_t payload_bytes = 0;  // FRAME data bytes
    std::size_t wire_bytes = 0;     // the message on the wire, once written
    double write_ms = 0;
    bool written = false;
  };

  bool linked() const { return link_ != nullptr && link_->connected(); }
  bool capture_and_send();
  bool detect_locally(InFlight& f, std::chrono::steady_clock::time_point start);
  void stretch(std::chrono::steady_clock::time_point start) const;
  void on_event(const link::LinkEvent& e);
  void on_answer(InFlight& f, const link::LinkEvent& e);
  void log_frame(const InFlight& f, const char* outcome, const link::LinkEvent* answer,
                 const Selection* selection, const calib::GraspPose* pose, double total_ms);
  void expire(hal::TimePoint now);

  LoopConfig config_;
  hal::Camera& camera_;
  std::vector<std::unique_ptr<FrameEncoder>> encoders_;
  std::unique_ptr<LocalDetector> local_;
  link::LinkEvent local_answer_;  // reused: LOCAL's answer, shaped like the server's
  offload::Selector selector_;
  link::RobotLink* link_;
  GripperPort gripper_;
  const calib::Calibration& calibration_;
  std::FILE* log_;
  std::FILE* arm_;

  std::vector<std::uint8_t> rgb_;
  protocol::Frame frame_;
  std::vector<InFlight> in_flight_;
  LoopTotals totals_;
  hal::TimePoint next_capture_{};
  std::uint64_t finished_ = 0;
  std::uint64_t burst_ = 0;       // current burst number
  std::uint32_t burst_left_ = 0;  // frames of the current burst still to capture
  bool camera_ended_ = false;
};

}  // namespace edgegrasp::edge_fw::app
