#include "grasp_dataset.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "edgegrasp/sim/cornell_io.hpp"

namespace edgegrasp::detect::tools {

namespace scene = edgegrasp::sim;

std::vector<LabelledImage> load_cornell_folder(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir))
    throw std::runtime_error("not a folder: " + dir.string());
  std::vector<LabelledImage> out;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string file = entry.path().filename().string();
    if (!entry.is_regular_file() || file.rfind("pcd", 0) != 0 || file.size() < 8 ||
        file.substr(file.size() - 5) != "r.png") {
      continue;
    }
    const std::string stem = file.substr(0, file.size() - 5);
    const auto cpos = entry.path().parent_path() / (stem + "cpos.txt");
    const auto rects = scene::parse_cornell_rectangles(scene::read_text_file(cpos));
    std::vector<int> ids(rects.size(), 1);
    const auto cobj = entry.path().parent_path() / (stem + "cobj.txt");
    if (std::filesystem::exists(cobj)) {
      std::istringstream in(scene::read_text_file(cobj));
      ids.clear();
      int id = 0;
      while (in >> id) ids.push_back(id);
      if (ids.size() != rects.size()) {
        throw std::runtime_error(cobj.string() + " has " + std::to_string(ids.size()) +
                                 " ids for " + std::to_string(rects.size()) + " rectangles");
      }
    }
    LabelledImage img{std::filesystem::relative(entry.path(), dir).string(), entry.path(), {}};
    for (std::size_t i = 0; i < rects.size(); ++i) {
      const auto& r = rects[i];
      img.truths.push_back({static_cast<float>(r.centre.x), static_cast<float>(r.centre.y),
                            static_cast<float>(r.width), static_cast<float>(r.height),
                            static_cast<float>(r.angle), ids[i]});
    }
    out.push_back(std::move(img));
  }
  if (out.empty()) throw std::runtime_error("no pcd*r.png images in " + dir.string());
  std::sort(out.begin(), out.end(),
            [](const LabelledImage& a, const LabelledImage& b) { return a.name < b.name; });
  return out;
}

Predictions read_predictions(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read predictions " + path.string());
  Predictions out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    Grasp g;
    if (!(fields >> name >> g.cx >> g.cy >> g.width >> g.height >> g.angle >> g.score)) {
      throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                               ": expected '<image> cx cy width height angle score'");
    }
    out[name].push_back(g);
  }
  return out;
}

void append_predictions(std::string& out, const std::string& name,
                        const std::vector<Grasp>& grasps) {
  char buf[160];
  for (const Grasp& g : grasps) {
    std::snprintf(buf, sizeof buf, " %.3f %.3f %.3f %.3f %.6f %.6f\n", static_cast<double>(g.cx),
                  static_cast<double>(g.cy), static_cast<double>(g.width),
                  static_cast<double>(g.height), static_cast<double>(g.angle),
                  static_cast<double>(g.score));
    out += name;
    out += buf;
  }
}

}  // namespace edgegrasp::detect::tools
