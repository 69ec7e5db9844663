#pragma once
// Writes one scene as a Cornell-format sample plus our per-object annotation:
//   pcdNNNNr.png     the colour image
//   pcdNNNNcpos.txt  grasp rectangles, four "x y" corners each (Cornell's positive rectangles)
//   pcdNNNNcobj.txt  the object id of each rectangle, one per line, same order
//   pcdNNNNmask.png  8-bit object ids per pixel (0 = table)
#include <filesystem>

#include "edgegrasp/sim/scene.hpp"

namespace edgegrasp::sim {

std::string cornell_stem(int index);  // "pcd0007" (at least four digits)
void write_cornell_sample(const std::filesystem::path& dir, int index, const Scene& scene);

}  // namespace edgegrasp::sim
