#pragma once
// Cornell grasp-rectangle text files (`pcdNNNNcpos.txt`): four corners per rectangle, one "x y"
// point per line, in the order of GraspRect::corners(). Our per-object companion file
// (`pcdNNNNcobj.txt`) holds one object id per rectangle, in the same order.
#include <filesystem>
#include <string>
#include <vector>

#include "edgegrasp/sim/grasp_rect.hpp"

namespace edgegrasp::sim {

std::string format_cornell_rectangles(const std::vector<GraspRect>& grasps);
// Parses rectangles back; object ids are 0. Rectangles with a NaN coordinate (they occur in the
// real dataset) are skipped. Throws std::runtime_error naming the line on malformed text.
std::vector<GraspRect> parse_cornell_rectangles(const std::string& text);
GraspRect rect_from_corners(const std::array<Vec2, 4>& corners);

void write_text_file(const std::filesystem::path& path, const std::string& text);
std::string read_text_file(const std::filesystem::path& path);

}  // namespace edgegrasp::sim
