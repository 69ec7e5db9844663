// edgegrasp-eval-grasps --data DIR (--model MODEL_DIR | --predictions FILE) [--dump FILE]
// Rectangle-metric accuracy on a Cornell-format folder: image-wise top-1 over all images, over
// single-object images, and OCID-style per object.
#include <CLI/CLI.hpp>
#include <cstdio>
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
    int evaluated = 0, top1 = 0, single = 0, single_ok = 0;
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
    std::printf("image-wise top-1, single-object images: %.2f %% (%d/%d)\n", pct(single_ok, single),
                single_ok, single);
    std::printf("per-object: %.2f %% (%d/%d)\n", pct(objects.correct, objects.objects),
                objects.correct, objects.objects);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edgegrasp-eval-grasps: %s\n", e.what());
    return 1;
  }
  return 0;
}
