#include "edgegrasp/edge_fw/calib/point_file.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

namespace edgegrasp::edge_fw::calib {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

// A whole field as a finite double (std::from_chars: no locale, no leading '+').
bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(out);
}

bool parse_row(std::string_view line, double (&v)[4]) {
  for (int i = 0; i < 4; ++i) {
    const auto comma = line.find(',');
    const bool last = i == 3;
    if (last != (comma == std::string_view::npos)) return false;  // too few or too many fields
    if (!parse_double(line.substr(0, comma), v[i])) return false;
    if (!last) line.remove_prefix(comma + 1);
  }
  return true;
}

}  // namespace

Result<std::vector<PointCorrespondence>> parse_point_csv(std::string_view text) {
  std::vector<PointCorrespondence> points;
  bool seen_content = false;
  std::size_t line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const auto nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    if (const auto hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    line = trim(line);
    if (line.empty()) continue;
    double v[4] = {};
    const bool first = !seen_content;
    seen_content = true;
    if (!parse_row(line, v)) {
      if (first) continue;  // the header line
      return Error{
          ErrorCode::kParse, "line " + std::to_string(line_no),
          "expected four finite numbers u,v,x_mm,y_mm (got \"" + std::string(line) + "\")"};
    }
    points.push_back({Eigen::Vector2d(v[0], v[1]), Eigen::Vector2d(v[2], v[3])});
  }
  return points;
}

Result<std::vector<PointCorrespondence>> load_point_csv(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{ErrorCode::kIo, path, "cannot open for reading"};
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  Result<std::vector<PointCorrespondence>> points = parse_point_csv(text);
  if (!points) {
    Error e = points.error();
    e.where = path + " " + e.where;
    return e;
  }
  return points;
}

}  // namespace edgegrasp::edge_fw::calib
