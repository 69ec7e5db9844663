#pragma once
// A Cornell-format folder's ground truth (pcd*r.png + pcd*cpos.txt, optional pcd*cobj.txt) and
// the evaluator's predictions file:
//   # comment
//   <image path relative to the folder> cx cy width height angle_rad score
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "edgegrasp/detect/grasp.hpp"
#include "edgegrasp/detect/rect_metric.hpp"

namespace edgegrasp::detect::tools {

struct LabelledImage {
  std::string name;  // relative to the folder, e.g. "pcd0003r.png"
  std::filesystem::path image_path;
  std::vector<GroundTruth> truths;
};

// Throws std::runtime_error when the folder has no images or a rectangle file is bad.
std::vector<LabelledImage> load_cornell_folder(const std::filesystem::path& dir);

using Predictions = std::map<std::string, std::vector<Grasp>>;
Predictions read_predictions(const std::filesystem::path& path);
void append_predictions(std::string& out, const std::string& name,
                        const std::vector<Grasp>& grasps);

}  // namespace edgegrasp::detect::tools
