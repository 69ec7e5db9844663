#include "edgegrasp/edge_fw/app/local_detector.hpp"

#include <string_view>
#include <utility>

#if EDGEGRASP_EDGE_APP_HAVE_LOCAL
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <filesystem>
#include <stdexcept>

#include "edgegrasp/detect/image_tensor.hpp"
#include "edgegrasp/detect/onnx_graph.hpp"
#include "edgegrasp/detect/params.hpp"
#include "edgegrasp/detect/two_stage.hpp"
#endif

namespace edgegrasp::edge_fw::app {

#if EDGEGRASP_EDGE_APP_HAVE_LOCAL
namespace {

using detect::Tensor;

class OpenCvLocalDetector final : public LocalDetector, private detect::StageGraphs {
 public:
  OpenCvLocalDetector(const std::filesystem::path& dir, detect::DetectorParams params)
      : params_(std::move(params)),
        backbone_((dir / "backbone_rpn.onnx").string(), {"image"},
                  {"features", "rpn_logits", "rpn_deltas"}),
        head_((dir / "roi_head.onnx").string(), {"pooled"}, {"cls_logits", "bbox_deltas"}),
        image_({1, 3, params_.input_height, params_.input_width}) {}

  const std::string& name() const override { return name_; }

  bool detect(std::span<const std::uint8_t> rgb, std::vector<protocol::Grasp>& out,
              std::string& error) override {
    const auto plane = static_cast<std::size_t>(params_.input_height) *
                       static_cast<std::size_t>(params_.input_width);
    if (rgb.size() != 3 * plane) {
      error = "local: image of " + std::to_string(rgb.size()) + " bytes, expected " +
              std::to_string(3 * plane);
      return false;
    }
    // uint8 RGB interleaved (HWC) -> float NCHW in [0, 1], the graphs' input (as the server).
    const auto w = static_cast<std::size_t>(params_.input_width);
    detect::to_planar_unit(rgb.data(), static_cast<std::size_t>(params_.input_height), w, 3 * w,
                           detect::ChannelOrder::kRgb, image_.data.data());
    try {
      auto lists = detect::detect_two_stage(*this, params_, image_);
      out = std::move(lists.at(0));
      return true;
    } catch (const cv::Exception& e) {
      error = std::string("local: opencv: ") + e.what();
    } catch (const std::exception& e) {
      error = std::string("local: ") + e.what();
    }
    return false;
  }

 private:
  std::vector<Tensor> backbone(const Tensor& images) override {
    return backbone_.run(std::span<const Tensor>(&images, 1));
  }
  std::vector<Tensor> roi_head(const Tensor& pooled) override {
    return head_.run(std::span<const Tensor>(&pooled, 1));
  }

  std::string name_ = "local";
  detect::DetectorParams params_;
  detect::OnnxGraph backbone_, head_;  // the server's OpenCV backend runs the same wrapper
  Tensor image_;
};

}  // namespace

std::unique_ptr<LocalDetector> make_local_detector(const std::string& model_dir,
                                                   std::int32_t height, std::int32_t width,
                                                   int threads, std::string& error) {
  const std::filesystem::path dir(model_dir);
  try {
    auto params = detect::load_params(dir / "detector.cfg");
    if (params.input_height != height || params.input_width != width) {
      error = "local: the detector in " + model_dir + " is for " +
              std::to_string(params.input_width) + "x" + std::to_string(params.input_height) +
              ", the loop runs " + std::to_string(width) + "x" + std::to_string(height);
      return nullptr;
    }
    if (threads > 0) cv::setNumThreads(threads);
    return std::make_unique<OpenCvLocalDetector>(dir, std::move(params));
  } catch (const cv::Exception& e) {
    error = "local: cannot load the detector graphs in " + model_dir + ": " + e.what();
  } catch (const std::exception& e) {
    error = "local: " + model_dir + ": " + e.what();
  }
  return nullptr;
}

bool have_local() noexcept {
  return true;
}

#else

std::unique_ptr<LocalDetector> make_local_detector(const std::string& /*model_dir*/,
                                                   std::int32_t /*height*/, std::int32_t /*width*/,
                                                   int /*threads*/, std::string& error) {
  error = local_support().error().describe();
  return nullptr;
}

bool have_local() noexcept {
  return false;
}

#endif

Result<void> local_support() {
  if (have_local()) return {};
  return Error{ErrorCode::kUnavailable, "local",
               "this build has no OpenCV DNN (the LOCAL scheme needs it)"};
}

Result<std::unique_ptr<LocalDetector>> local_option_for_auto(const std::string& model_dir,
                                                             std::int32_t height,
                                                             std::int32_t width, int threads,
                                                             std::FILE* log) {
  Error why;
  if (auto support = local_support(); !support) {
    why = support.error();
  } else {
    std::string error;
    if (auto local = make_local_detector(model_dir, height, width, threads, error)) return local;
    // make_local_detector's reasons start with "local: ".
    constexpr std::string_view kPrefix = "local: ";
    if (error.starts_with(kPrefix)) error.erase(0, kPrefix.size());
    why = Error{ErrorCode::kUnreadable, "local", std::move(error)};
  }
  if (log != nullptr) {
    std::string text;
    for (const char c : why.describe()) {
      if (c == '"' || c == '\\') text += '\\';
      text += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
    }
    std::fprintf(log, "{\"event\":\"local_unavailable\",\"why\":\"%s\"}\n", text.c_str());
    std::fflush(log);
  }
  return why;
}

}  // namespace edgegrasp::edge_fw::app
