// edgegrasp-eval-grasps --data DIR (--model MODEL_DIR | --predictions FILE) [--dump FILE]
// Rectangle-metric accuracy on a Cornell-format folder: image-wise top-1 and top-5 over all
// images, top-1 over single-object images, OCID-style per object, the share of images with no
// grasp, and why each wrong best grasp is wrong (no grasp / on background / wrong angle / size /
// wrong position: det::classify_top1; "on an object" from the image's pcdNNNNmask.png when the
// folder has one).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "grasp_dataset.hpp"
#include "rgb_tensor.hpp"
#include "torch_grasp_detector.hpp"

namespace det = edgegrasp::detect;

int main(int argc, char** argv) {
  CLI::App app{"Grasp accuracy with the rectangle metric (30 deg, Jaccard > 0.25)"};
  std::string data_dir, model_dir, predictions_path, dump_path;
  det::MetricParams metric;
  app.add_option("--data", data_dir, "Cornell-format folder")->required();
  auto* model_opt = app.add_option("--model", model_dir, "run this exported model");
  auto* pred_opt = app.add_option("--predictions", predictions_path, "evaluate this file instead");
  model_opt->excludes(pred_opt);
  app.add_option("--dump", dump_path, "write the model's predictions here");
  app.add_option("--max-angle", metric.max_angle_deg, "degrees")->capture_default_str();
  app.add_option("--min-jaccard", metric.min_jaccard, "")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (model_dir.empty() == predictions_path.empty()) {
    std::fprintf(stderr, "edgegrasp-eval-grasps: give exactly one of --model or --predictions\n");
    return 2;
  }
  try {
    const auto images = det::tools::load_cornell_folder(data_dir);
    det::tools::Predictions predictions;
    std::unique_ptr<det::tools::TorchGraspDetector> detector;
    if (!predictions_path.empty()) predictions = det::tools::read_predictions(predictions_path);
    if (!model_dir.empty()) detector = std::make_unique<det::tools::TorchGraspDetector>(model_dir);
    std::string dump = "# image cx cy width height angle_rad score\n";
    int evaluated = 0, top1 = 0, top5 = 0, single = 0, single_ok = 0, empty = 0;
    std::map<det::Failure, int> failures;
    det::ObjectScore objects;
    for (const auto& img : images) {
      if (img.truths.empty()) continue;  // nothing graspable is annotated
      std::vector<det::Grasp> grasps;
      if (detector) {
        const cv::Mat bgr = cv::imread(img.image_path.string(), cv::IMREAD_COLOR);
        if (bgr.empty()) throw std::runtime_error("cannot read image " + img.image_path.string());
        grasps = detector->detect(det::tools::bgr_to_nchw_rgb(bgr), bgr.rows, bgr.cols).grasps;
        det::tools::append_predictions(dump, img.name, grasps);
      } else if (auto it = predictions.find(img.name); it != predictions.end()) {
        grasps = it->second;
      }
      const bool ok = det::image_top1_correct(grasps, img.truths, metric);
      ++evaluated;
      top1 += ok ? 1 : 0;
      top5 += det::image_topk_correct(grasps, img.truths, 5, metric) ? 1 : 0;
      empty += grasps.empty() ? 1 : 0;
      if (!ok) {
        auto mask_path = img.image_path;
        mask_path.replace_filename(img.image_path.filename().string().substr(
                                       0, img.image_path.filename().string().size() - 5) +
                                   "mask.png");
        const cv::Mat mask = std::filesystem::exists(mask_path)
                                 ? cv::imread(mask_path.string(), cv::IMREAD_UNCHANGED)
                                 : cv::Mat();
        std::function<bool(float, float)> on_object;
        if (!mask.empty()) {
          on_object = [&mask](float x, float y) {
            const int c = std::clamp(static_cast<int>(x), 0, mask.cols - 1);
            const int r = std::clamp(static_cast<int>(y), 0, mask.rows - 1);
            return mask.depth() == CV_16U ? mask.at<std::uint16_t>(r, c) != 0
                                          : mask.at<std::uint8_t>(r, c) != 0;
          };
        }
        ++failures[det::classify_top1(grasps, img.truths, on_object, metric)];
      }
      std::set<int> ids;
      for (const auto& t : img.truths) ids.insert(t.object_id);
      if (ids.size() == 1) {
        ++single;
        single_ok += ok ? 1 : 0;
      }
      const auto s = det::per_object_correct(grasps, img.truths, metric);
      objects.correct += s.correct;
      objects.objects += s.objects;
    }
    if (!dump_path.empty()) {
      FILE* f = std::fopen(dump_path.c_str(), "w");
      if (f == nullptr || std::fputs(dump.c_str(), f) < 0 || std::fclose(f) != 0) {
        throw std::runtime_error("cannot write " + dump_path);
      }
    }
    auto pct = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
    std::printf("images: %d (single-object %d), objects: %d\n", evaluated, single, objects.objects);
    std::printf("image-wise top-1: %.2f %% (%d/%d)\n", pct(top1, evaluated), top1, evaluated);
    std::printf("image-wise top-5: %.2f %% (%d/%d)\n", pct(top5, evaluated), top5, evaluated);
    std::printf("images with no grasp: %.2f %% (%d/%d)\n", pct(empty, evaluated), empty, evaluated);
    std::printf("image-wise top-1, single-object images: %.2f %% (%d/%d)\n", pct(single_ok, single),
                single_ok, single);
    std::printf("per-object: %.2f %% (%d/%d)\n", pct(objects.correct, objects.objects),
                objects.correct, objects.objects);
    const int wrong = evaluated - top1;
    std::printf("wrong best grasps: %d:", wrong);
    for (const auto f :
         {det::Failure::kNoGrasp, det::Failure::kBackground, det::Failure::kWrongAngle,
          det::Failure::kSize, det::Failure::kWrongPosition}) {
      const std::string_view name = det::to_string(f);
      std::printf(" %.*s %d (%.1f %%)%s", static_cast<int>(name.size()), name.data(), failures[f],
                  pct(failures[f], wrong), f == det::Failure::kWrongPosition ? "" : ",");
    }
    std::printf("\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edgegrasp-eval-grasps: %s\n", e.what());
    return 1;
  }
  return 0;
}
