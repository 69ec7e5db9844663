// edgegrasp-scenes: writes a folder of synthetic scenes in the Cornell grasp format.
//   edgegrasp-scenes --out DIR --count N --seed S --objects A-B [--width 320 --height 240]
// Image i is generated from derive_seed(S, i), so a run can be split or extended (--first-index)
// and reproduces the same files.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cornell_writer.hpp"
#include "edgegrasp/sim/cornell_io.hpp"
#include "edgegrasp/sim/rng.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace scene = edgegrasp::sim;

namespace {

std::vector<scene::RgbImage> load_textures(const std::filesystem::path& dir) {
  std::vector<scene::RgbImage> out;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const cv::Mat bgr = cv::imread(entry.path().string(), cv::IMREAD_COLOR);
    if (bgr.empty()) continue;
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    scene::RgbImage img{rgb.cols, rgb.rows, {}};
    img.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
    out.push_back(std::move(img));
  }
  if (out.empty()) throw std::runtime_error("no readable images in " + dir.string());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Synthetic table-top grasp scenes in the Cornell format"};
  std::string out_dir;
  int count = 0;
  std::uint64_t seed = 0;
  std::string objects = "1-5";
  int first_index = 0;
  std::string texture_dir;
  scene::SceneConfig config;
  app.add_option("--out", out_dir, "output folder (created)")->required();
  app.add_option("--count", count, "number of scenes")->required()->check(CLI::Range(1, 1000000));
  app.add_option("--seed", seed, "base seed")->required();
  app.add_option("--objects", objects, "objects per scene, A-B")->capture_default_str();
  app.add_option("--width", config.width, "image width")->capture_default_str();
  app.add_option("--height", config.height, "image height")->capture_default_str();
  app.add_option("--first-index", first_index, "index of the first scene")->capture_default_str();
  app.add_option("--textures", texture_dir, "folder of natural images used as table textures");
  app.add_option("--plate", config.plate_px, "gripper plate size, px")->capture_default_str();
  app.add_option("--max-opening", config.max_opening_px, "gripper max opening, px")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    if (!scene::parse_object_range(objects, config)) {
      throw std::invalid_argument("--objects wants A-B (e.g. 1-5), got '" + objects + "'");
    }
    std::vector<scene::RgbImage> textures;
    if (!texture_dir.empty()) textures = load_textures(texture_dir);
    config.table_textures = textures;
    std::filesystem::create_directories(out_dir);
    std::size_t rects = 0;
    for (int i = 0; i < count; ++i) {
      const int index = first_index + i;
      const auto s = scene::generate_scene(
          config, scene::derive_seed(seed, static_cast<std::uint64_t>(index)));
      scene::write_cornell_sample(out_dir, index, s);
      rects += s.grasps.size();
    }
    std::printf("edgegrasp-scenes: wrote %d scenes (%zu grasp rectangles) to %s\n", count, rects,
                out_dir.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edgegrasp-scenes: %s\n", e.what());
    return 1;
  }
  return 0;
}
