#pragma once
// The LOCAL scheme (the source design's pure on-device processing, "MO"): the shipped two-stage
// grasp detector run on the board itself, through OpenCV DNN on the exported ONNX graphs
// (models/detector: backbone_rpn.onnx, roi_head.onnx, detector.cfg) and detect/'s C++ half, the
// same code the server runs between its graphs. No byte leaves the device, and it keeps working
// while the link is down. Built where the edge build has OpenCV DNN (host builds; the cross
// sysroots have none): elsewhere make_local_detector says so.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/result.hpp"
#include "edgegrasp/protocol/grasp.hpp"

namespace edgegrasp::edge_fw::app {

class LocalDetector {
 public:
  virtual ~LocalDetector() = default;
  virtual const std::string& name() const = 0;  // "local"
  // `rgb` is height x width x 3 (the size given at construction). Fills `out` with the grasps,
  // best first, in pixels (the server's answer for the same image); false with `error` on failure.
  virtual bool detect(std::span<const std::uint8_t> rgb, std::vector<protocol::Grasp>& out,
                      std::string& error) = 0;
};

// nullptr with `error` when this build has no OpenCV DNN, a graph or detector.cfg is missing or
// refused, or the detector was trained for another image size than height x width.
std::unique_ptr<LocalDetector> make_local_detector(const std::string& model_dir,
                                                   std::int32_t height, std::int32_t width,
                                                   int threads, std::string& error);
bool have_local() noexcept;

// Whether this build can run LOCAL at all: ok where it has OpenCV DNN, else kUnavailable ("local":
// the reason). have_local() is local_support().ok().
Result<void> local_support();

// AUTO's LOCAL option. AUTO offers LOCAL only where it can run; where it cannot (no OpenCV DNN in
// this build, or the detector does not load or fit the image size) the option is left out, and
// this says so once at start on `log` (when not null) as
//   {"event":"local_unavailable","why":"<the reason>"}
// and returns the reason (kUnavailable for the build, kUnreadable for the detector; where "local").
Result<std::unique_ptr<LocalDetector>> local_option_for_auto(const std::string& model_dir,
                                                             std::int32_t height,
                                                             std::int32_t width, int threads,
                                                             std::FILE* log);

}  // namespace edgegrasp::edge_fw::app
