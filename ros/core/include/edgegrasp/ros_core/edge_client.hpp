#pragma once
// The edge pipeline for a middleware front end (the ROS 1 node; a ROS 2 node would be one more
// thin layer over this): one RGB image in -> the FRAME of the configured scheme (the edge
// application's own FrameEncoder: the int8 encoder and rANS for LATENT, libturbojpeg for JPEG,
// or RAW) -> link::RobotLink over TLS 1.3 -> the server's grasps, each turned into a base-frame
// pose and opening in mm by the calibration, and the edge selector's choice. No ROS here.
//
// This header is C++17 and includes nothing of the edge library: ROS 1's generated message
// headers do not compile as C++20 (they use std::allocator<void>::rebind, removed in C++20), so
// the ROS translation units are C++17 while the implementation (edge_client.cpp) is C++20.
//
// Threading: like link::RobotLink, submit() and poll() must be called from one thread.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace edgegrasp::ros_core {

struct EdgeClientConfig {
  std::string host = "127.0.0.1";
  std::uint16_t port = 7443;
  std::string server_name = "localhost";  // checked against the server certificate
  bool insecure = false;                  // plaintext, for a server started --insecure
  std::string ca, cert, key;              // PEM files (TLS 1.3, mutual authentication)
  std::string device = "robot-1";         // HELLO's device id (must match the certificate)
  std::string models = "models/codec";    // folder of encoder_N.egm
  int point = 1;                          // codec operating point (HELLO names one)
  std::string scheme = "latent";          // latent, jpeg, raw
  int jpeg_quality = 75;
  std::uint32_t threads = 1;   // encoder threads
  std::string calibration;     // camera/table calibration JSON; empty: pixels only
  double grasp_height_mm = 0;  // the plane the jaws close in, above the table
  // The edge selector's limits (edge_fw/app grasp_selector.hpp).
  double min_score = 0.5, min_opening_mm = 5.0, max_opening_mm = 85.0;
  int max_age_ms = 500;
  int answer_timeout_ms = 3000;   // an unanswered frame is given up after this
  std::size_t max_in_flight = 2;  // more images than this waiting for answers: skip the new one
};

enum class Outcome : std::uint8_t {
  kAnswered,  // the server's grasps
  kDropped,   // the link never wrote it (superseded by a newer frame)
  kLost,      // its connection ended before the answer
  kTimedOut,  // no answer within answer_timeout_ms
};
const char* to_string(Outcome o);

// protocol::Grasp: image pixels (SPEC.md 5.4).
struct GraspPx {
  float cx = 0, cy = 0, width = 0, height = 0, angle = 0, score = 0;
  std::uint16_t object_id = 0;
  std::array<float, 4> object_box{};  // x0, y0, x1, y1
};

// calib::GraspPose: base frame, mm.
struct BasePose {
  std::array<double, 3> position_mm{};
  std::array<double, 4> orientation_xyzw{0, 0, 0, 1};  // R_base_gripper
  std::array<double, 3> closing_axis{};                // unit, base frame
  std::array<double, 3> plate_axis{};                  // unit: approach x closing axis
  double opening_mm = 0, plate_mm = 0, yaw_rad = 0, height_above_table_mm = 0;
};

struct FrameResult {
  std::uint64_t token = 0;  // the caller's, from submit()
  Outcome outcome = Outcome::kAnswered;
  std::string scheme;  // the encoder's name
  std::size_t payload_bytes = 0;
  double encode_ms = 0, total_ms = 0;                 // total: submit() -> answer
  double queue_ms = 0, decode_ms = 0, detect_ms = 0;  // the server's
  std::vector<GraspPx> grasps;                        // best first
  // One per grasp (same order); nullopt without a calibration or where the conversion refused.
  std::vector<std::optional<BasePose>> poses;
  int selected = -1;    // the grasp the edge selector would execute; -1: none
  std::string refusal;  // why none (the selector's reason)
};

enum class SubmitStatus : std::uint8_t {
  kSent,
  kNotConnected,  // the link is (re)connecting: try the next image
  kBusy,          // max_in_flight images are waiting for answers
  kEncodeError,   // `error` says why
};

class EdgeClient {
 public:
  // Loads the model and the calibration and starts the link (it connects in the background).
  // Encoders are planned for the size of the first image, and again if it changes. nullptr with
  // `error` set on a configuration error.
  static std::unique_ptr<EdgeClient> create(const EdgeClientConfig& config, std::string& error);
  ~EdgeClient();
  EdgeClient(const EdgeClient&) = delete;
  EdgeClient& operator=(const EdgeClient&) = delete;

  // `rgb`: packed 8-bit RGB, height x width x 3 bytes. `token` comes back in the FrameResult.
  SubmitStatus submit(const std::uint8_t* rgb, std::size_t bytes, int width, int height,
                      std::uint64_t token, std::string& error);

  // Handles the link's events for up to `timeout_ms` and reports every finished frame.
  void poll(int timeout_ms, const std::function<void(const FrameResult&)>& on_result);

  bool connected() const;
  bool has_calibration() const;
  std::size_t in_flight() const;
  const std::string& scheme_name() const;
  // BYE; answers still arrive until the server's BYE or `drain_ms`, then the link stops.
  void close(int drain_ms);

  struct Impl;

 private:
  explicit EdgeClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgegrasp::ros_core
