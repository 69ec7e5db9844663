#include "edgegrasp/detect/params.hpp"

#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

namespace edgegrasp::detect {

namespace {

std::vector<double> numbers_of(std::istringstream& in, const std::string& where) {
  std::vector<double> out;
  std::string tok;
  while (in >> tok) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size()) throw std::runtime_error(where + ": '" + tok + "' is not a number");
    out.push_back(v);
  }
  if (out.empty()) throw std::runtime_error(where + ": key without a value");
  return out;
}

}  // namespace

DetectorParams load_params(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot read detector parameters " + path.string());
  DetectorParams p;
  using Setter = std::function<void(const std::vector<double>&, const std::string&)>;
  auto one = [](const std::vector<double>& v, const std::string& where) {
    if (v.size() != 1) throw std::runtime_error(where + ": expected one value");
    return v[0];
  };
  auto integer = [&](int& dst) {
    return Setter([&dst, one](const std::vector<double>& v, const std::string& w) {
      dst = static_cast<int>(one(v, w));
    });
  };
  auto real = [&](float& dst) {
    return Setter([&dst, one](const std::vector<double>& v, const std::string& w) {
      dst = static_cast<float>(one(v, w));
    });
  };
  auto list = [](std::vector<float>& dst) {
    return Setter([&dst](const std::vector<double>& v, const std::string&) {
      dst.assign(v.begin(), v.end());
    });
  };
  auto quad = [](std::array<float, 4>& dst) {
    return Setter([&dst](const std::vector<double>& v, const std::string& w) {
      if (v.size() != 4) throw std::runtime_error(w + ": expected four values");
      for (std::size_t i = 0; i < 4; ++i) dst[i] = static_cast<float>(v[i]);
    });
  };
  int aligned = 1;
  const std::map<std::string, Setter> setters = {
      {"input_height", integer(p.input_height)},
      {"input_width", integer(p.input_width)},
      {"feature_stride", integer(p.feature_stride)},
      {"feature_channels", integer(p.feature_channels)},
      {"num_angle_bins", integer(p.num_angle_bins)},
      {"anchor_sizes", list(p.anchor_sizes)},
      {"anchor_ratios", list(p.anchor_ratios)},
      {"rpn_box_weights", quad(p.rpn_box_weights)},
      {"head_box_weights", quad(p.head_box_weights)},
      {"box_clip", real(p.box_clip)},
      {"pre_nms_top_n", integer(p.pre_nms_top_n)},
      {"post_nms_top_n", integer(p.post_nms_top_n)},
      {"rpn_nms_iou", real(p.rpn_nms_iou)},
      {"min_box_size", real(p.min_box_size)},
      {"roi_size", integer(p.roi_size)},
      {"roi_sampling_ratio", integer(p.roi_sampling_ratio)},
      {"roi_aligned", integer(aligned)},
      {"grasp_nms_iou", real(p.grasp_nms_iou)},
      {"max_grasps", integer(p.max_grasps)},
  };
  std::string line;
  int line_no = 0;
  while (std::getline(file, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream in(line);
    std::string key;
    if (!(in >> key)) continue;
    const std::string where = path.string() + ":" + std::to_string(line_no) + " (" + key + ")";
    const auto it = setters.find(key);
    if (it == setters.end()) throw std::runtime_error(where + ": unknown key");
    it->second(numbers_of(in, where), where);
  }
  p.roi_aligned = aligned != 0;
  if (p.feature_stride <= 0 || p.num_angle_bins <= 0 || p.roi_size <= 0 || p.anchor_sizes.empty() ||
      p.anchor_ratios.empty() || p.input_height <= 0 || p.input_width <= 0) {
    throw std::runtime_error(path.string() + ": sizes, strides and counts must be positive");
  }
  return p;
}

}  // namespace edgegrasp::detect
