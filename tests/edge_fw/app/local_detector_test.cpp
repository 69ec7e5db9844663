// The LOCAL scheme's detector: the shipped ONNX graphs on OpenCV DNN with detect/'s C++ half, on
// the board. It must answer exactly what the server answers for the same image (the server's
// two-stage detector on its OpenCV DNN backend), find grasps on generated scenes, and refuse a
// missing, corrupt or mismatched model with a message that says what is wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "edgegrasp/detect/params.hpp"
#include "edgegrasp/detect/rect_metric.hpp"
#include "edgegrasp/edge_fw/app/local_detector.hpp"
#include "edgegrasp/server/infer/backend.hpp"
#include "edgegrasp/server/infer/two_stage_detector.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace fs = std::filesystem;
namespace app = edgegrasp::edge_fw::app;
namespace detect = edgegrasp::detect;
namespace scene = edgegrasp::sim;
namespace ei = edgegrasp::server::infer;

namespace {

const std::string kModels = EDGEGRASP_MODEL_DIR;

scene::Scene make_scene(std::uint64_t seed) {
  scene::SceneConfig c;
  c.min_objects = 1;
  c.max_objects = 3;
  return scene::generate_scene(c, seed);
}

ei::Tensor to_tensor(const scene::RgbImage& img) {
  ei::Tensor t({1, 3, img.height, img.width});
  const auto plane = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
  for (std::size_t c = 0; c < 3; ++c) {
    for (std::size_t i = 0; i < plane; ++i) {
      t.data[c * plane + i] = static_cast<float>(img.rgb[3 * i + c]) * (1.0F / 255.0F);
    }
  }
  return t;
}

fs::path scratch(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("edgegrasp_local_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST(LocalDetector, SameGraspsAsTheServerForTheSameImage) {
  ASSERT_TRUE(app::have_local());
  std::string error;
  auto local = app::make_local_detector(kModels, 240, 320, 1, error);
  ASSERT_NE(local, nullptr) << error;
  ei::BackendOptions bo;
  bo.kind = "opencv";
  bo.graphs[static_cast<std::size_t>(ei::Graph::kBackbone)] = {
      kModels + "/backbone_rpn.onnx", {"image"}, {"features", "rpn_logits", "rpn_deltas"}};
  bo.graphs[static_cast<std::size_t>(ei::Graph::kRoiHead)] = {
      kModels + "/roi_head.onnx", {"pooled"}, {"cls_logits", "bbox_deltas"}};
  auto backend = ei::make_backend(bo);
  ei::TwoStageDetector server(*backend, detect::load_params(kModels + "/detector.cfg"));
  for (std::uint64_t seed : {11U, 12U, 13U}) {
    const auto s = make_scene(seed);
    std::vector<edgegrasp::protocol::Grasp> mine;
    ASSERT_TRUE(local->detect(s.image.rgb, mine, error)) << error;
    const auto theirs = server.detect(to_tensor(s.image));
    ASSERT_EQ(theirs.size(), 1U);
    ASSERT_FALSE(mine.empty()) << "seed " << seed;
    EXPECT_EQ(mine, theirs[0]) << "seed " << seed;
  }
}

// The generator's own scenes are in the detector's domain (its model card: 95-96 % image-wise):
// most of 10 unseen seeds must have a correct best grasp on the edge too.
TEST(LocalDetector, BestGraspCorrectOnMostGeneratedScenes) {
  std::string error;
  auto local = app::make_local_detector(kModels, 240, 320, 1, error);
  ASSERT_NE(local, nullptr) << error;
  int correct = 0;
  for (std::uint64_t seed = 9000; seed < 9010; ++seed) {
    const auto s = make_scene(seed);
    std::vector<edgegrasp::protocol::Grasp> out;
    ASSERT_TRUE(local->detect(s.image.rgb, out, error)) << error;
    std::vector<detect::GroundTruth> truth;
    for (const auto& g : s.grasps) {
      truth.push_back({static_cast<float>(g.centre.x), static_cast<float>(g.centre.y),
                       static_cast<float>(g.width), static_cast<float>(g.height),
                       static_cast<float>(g.angle), g.object_id});
    }
    std::vector<detect::Grasp> mine;
    for (const auto& g : out) mine.push_back({g.cx, g.cy, g.width, g.height, g.angle, g.score, 0});
    if (detect::image_top1_correct(mine, truth)) ++correct;
  }
  EXPECT_GE(correct, 8);
}

TEST(LocalDetector, WrongImageSizeIsAnErrorNotACrash) {
  std::string error;
  auto local = app::make_local_detector(kModels, 240, 320, 1, error);
  ASSERT_NE(local, nullptr) << error;
  std::vector<std::uint8_t> small(100 * 3);
  std::vector<edgegrasp::protocol::Grasp> out;
  EXPECT_FALSE(local->detect(small, out, error));
  EXPECT_NE(error.find("expected 230400"), std::string::npos) << error;
}

TEST(LocalDetector, RefusedModels_SayWhatIsWrong) {
  std::string error;
  EXPECT_EQ(app::make_local_detector(kModels, 480, 640, 1, error), nullptr);
  EXPECT_NE(error.find("is for 320x240"), std::string::npos) << error;

  const auto missing = scratch("missing");
  EXPECT_EQ(app::make_local_detector(missing.string(), 240, 320, 1, error), nullptr);
  EXPECT_NE(error.find("detector.cfg"), std::string::npos) << error;

  // A truncated graph (a cut-off download) is refused at load, naming the folder.
  const auto corrupt = scratch("corrupt");
  fs::copy_file(kModels + "/detector.cfg", corrupt / "detector.cfg");
  fs::copy_file(kModels + "/roi_head.onnx", corrupt / "roi_head.onnx");
  {
    std::ifstream in(kModels + "/backbone_rpn.onnx", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(corrupt / "backbone_rpn.onnx", std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 3));
  }
  error.clear();
  EXPECT_EQ(app::make_local_detector(corrupt.string(), 240, 320, 1, error), nullptr);
  EXPECT_NE(error.find("cannot load the detector graphs"), std::string::npos) << error;
  fs::remove_all(missing);
  fs::remove_all(corrupt);
}
