#include "edgegrasp/sim/cornell_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace edgegrasp::sim {

std::string format_cornell_rectangles(const std::vector<GraspRect>& grasps) {
  std::string out;
  char line[64];
  for (const GraspRect& g : grasps) {
    for (const Vec2& c : g.corners()) {
      std::snprintf(line, sizeof line, "%.3f %.3f\n", c.x, c.y);
      out += line;
    }
  }
  return out;
}

GraspRect rect_from_corners(const std::array<Vec2, 4>& p) {
  GraspRect g;
  g.centre = 0.25 * (p[0] + p[1] + p[2] + p[3]);
  const Vec2 along = p[1] - p[0];
  const Vec2 across = p[2] - p[1];
  g.width = std::hypot(along.x, along.y);
  g.height = std::hypot(across.x, across.y);
  g.angle = wrap_half_turn(std::atan2(along.y, along.x));
  return g;
}

std::vector<GraspRect> parse_cornell_rectangles(const std::string& text) {
  std::vector<GraspRect> out;
  std::istringstream in(text);
  std::string line;
  std::array<Vec2, 4> corners{};
  int filled = 0;
  int line_no = 0;
  bool has_nan = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::string xs, ys, extra;
    if (!(fields >> xs >> ys) || (fields >> extra)) {
      throw std::runtime_error("cornell rectangles: line " + std::to_string(line_no) +
                               " is not two numbers: '" + line + "'");
    }
    double x = 0.0, y = 0.0;
    try {
      std::size_t used_x = 0, used_y = 0;
      x = std::stod(xs, &used_x);
      y = std::stod(ys, &used_y);
      if (used_x != xs.size() || used_y != ys.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::runtime_error("cornell rectangles: line " + std::to_string(line_no) +
                               " has a malformed number: '" + line + "'");
    }
    has_nan = has_nan || std::isnan(x) || std::isnan(y);
    corners[static_cast<std::size_t>(filled++)] = {x, y};
    if (filled == 4) {
      if (!has_nan) out.push_back(rect_from_corners(corners));
      filled = 0;
      has_nan = false;
    }
  }
  if (filled != 0) {
    throw std::runtime_error("cornell rectangles: " + std::to_string(line_no) +
                             " lines end inside a rectangle (need 4 points each)");
  }
  return out;
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace edgegrasp::sim
