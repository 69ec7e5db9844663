// The evaluator's reading side: a generated scene written in the Cornell format is read back,
// its ground truth used as predictions scores 100 %, and predictions survive their text file.
#include "grasp_dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "edgegrasp/sim/cornell_io.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace det = edgegrasp::detect;
namespace scene = edgegrasp::sim;

namespace {

std::filesystem::path write_scene_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  scene::SceneConfig config;
  config.min_objects = 4;
  config.max_objects = 6;
  const auto s = scene::generate_scene(config, 99);
  cv::Mat img(s.image.height, s.image.width, CV_8UC3,
              const_cast<std::uint8_t*>(s.image.rgb.data()));
  cv::imwrite((dir / "pcd0000r.png").string(), img);
  scene::write_text_file(dir / "pcd0000cpos.txt", scene::format_cornell_rectangles(s.grasps));
  std::string ids;
  for (const auto& g : s.grasps) ids += std::to_string(g.object_id) + "\n";
  scene::write_text_file(dir / "pcd0000cobj.txt", ids);
  return dir;
}

}  // namespace

TEST(GraspDataset, GroundTruthAsPredictions_ScoresEveryObject) {
  const auto dir = write_scene_folder("edgegrasp_dataset_test");
  const auto images = det::tools::load_cornell_folder(dir);
  ASSERT_EQ(images.size(), 1U);
  ASSERT_FALSE(images[0].truths.empty());
  std::vector<det::Grasp> as_pred;
  for (const auto& t : images[0].truths)
    as_pred.push_back({t.cx, t.cy, t.width, t.height, t.angle, 1.0F, 1});
  EXPECT_TRUE(det::image_top1_correct(as_pred, images[0].truths));
  const auto s = det::per_object_correct(as_pred, images[0].truths);
  EXPECT_GT(s.objects, 1);
  EXPECT_EQ(s.correct, s.objects);

  std::string text;
  det::tools::append_predictions(text, images[0].name, as_pred);
  scene::write_text_file(dir / "pred.txt", "# header\n" + text);
  const auto back = det::tools::read_predictions(dir / "pred.txt");
  ASSERT_EQ(back.at("pcd0000r.png").size(), as_pred.size());
  EXPECT_NEAR(back.at("pcd0000r.png")[0].angle, as_pred[0].angle, 1e-5);
  std::filesystem::remove_all(dir);
}

TEST(GraspDataset, MismatchedObjectIds_AreAnError) {
  const auto dir = write_scene_folder("edgegrasp_dataset_bad_test");
  scene::write_text_file(dir / "pcd0000cobj.txt", "1\n");
  EXPECT_THROW(det::tools::load_cornell_folder(dir), std::runtime_error);
  std::filesystem::remove_all(dir);
}
