// edgegrasp-detect IMAGE [--model DIR] [--out FILE.png] [--draw N] [--repeat N]
// Prints the grasps the two-stage detector finds and draws the best ones: red lines = the
// gripper's opening, blue lines = the parallel plates. --repeat times the whole detection.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "draw_grasp.hpp"
#include "rgb_tensor.hpp"
#include "torch_grasp_detector.hpp"

namespace det = edgegrasp::detect;

int main(int argc, char** argv) {
  CLI::App app{"Detect grasps in an image with the two-stage detector"};
  std::string image_path;
  std::string model_dir = EDGEGRASP_DEFAULT_MODEL_DIR;
  std::string out_path;
  int draw = 5;
  int repeat = 1;
  app.add_option("image", image_path, "input image (PNG/JPEG)")->required();
  app.add_option("--model", model_dir, "folder with backbone_rpn.pt, roi_head.pt, detector.cfg")
      ->capture_default_str();
  app.add_option("--out", out_path, "write the image with the grasps drawn here");
  app.add_option("--draw", draw, "how many of the best grasps to draw")->capture_default_str();
  app.add_option("--repeat", repeat, "run the detection N times and print the rate")
      ->check(CLI::Range(1, 100000));
  CLI11_PARSE(app, argc, argv);
  try {
    cv::Mat bgr = cv::imread(image_path, cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error("cannot read image " + image_path);
    det::tools::TorchGraspDetector detector(model_dir);
    const auto input = det::tools::bgr_to_nchw_rgb(bgr);
    det::tools::DetectionTrace trace;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < repeat; ++i) trace = detector.detect(input, bgr.rows, bgr.cols);
    const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
    std::printf("%zu proposals, %zu grasps\n", trace.proposals.size(), trace.grasps.size());
    std::printf("# cx cy width height angle_deg score\n");
    for (const auto& g : trace.grasps) {
      std::printf(
          "%.1f %.1f %.1f %.1f %.1f %.4f\n", static_cast<double>(g.cx), static_cast<double>(g.cy),
          static_cast<double>(g.width), static_cast<double>(g.height),
          static_cast<double>(g.angle) * 180.0 / std::numbers::pi, static_cast<double>(g.score));
    }
    if (repeat > 1) {
      std::printf("detect: %d runs in %.3f s = %.2f fps (%dx%d)\n", repeat, dt.count(),
                  repeat / dt.count(), bgr.cols, bgr.rows);
    }
    if (!out_path.empty()) {
      for (int i = std::min<int>(draw, static_cast<int>(trace.grasps.size())) - 1; i >= 0; --i) {
        det::tools::draw_grasp(bgr, trace.grasps[static_cast<std::size_t>(i)]);
      }
      if (!cv::imwrite(out_path, bgr)) throw std::runtime_error("cannot write " + out_path);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edgegrasp-detect: %s\n", e.what());
    return 1;
  }
  return 0;
}
