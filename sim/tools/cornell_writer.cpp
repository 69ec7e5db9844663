#include "cornell_writer.hpp"

#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "edgegrasp/sim/cornell_io.hpp"

namespace edgegrasp::sim {

std::string cornell_stem(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "pcd%04d", index);
  return name;
}

void write_cornell_sample(const std::filesystem::path& dir, int index, const Scene& scene) {
  const std::string stem = cornell_stem(index);
  // OpenCV wants BGR; the scene is RGB.
  cv::Mat rgb(scene.image.height, scene.image.width, CV_8UC3,
              const_cast<std::uint8_t*>(scene.image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite((dir / (stem + "r.png")).string(), bgr)) {
    throw std::runtime_error("cannot write " + (dir / (stem + "r.png")).string());
  }
  cv::Mat mask(scene.mask.height, scene.mask.width, CV_8UC1,
               const_cast<std::uint8_t*>(scene.mask.labels.data()));
  if (!cv::imwrite((dir / (stem + "mask.png")).string(), mask)) {
    throw std::runtime_error("cannot write " + (dir / (stem + "mask.png")).string());
  }
  write_text_file(dir / (stem + "cpos.txt"), format_cornell_rectangles(scene.grasps));
  std::string ids;
  for (const GraspRect& g : scene.grasps) ids += std::to_string(g.object_id) + "\n";
  write_text_file(dir / (stem + "cobj.txt"), ids);
}

}  // namespace edgegrasp::sim
