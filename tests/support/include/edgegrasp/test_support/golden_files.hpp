#pragma once
// Test helper: the golden vectors of models/golden/ (see its README.md).

#include <cstdint>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace edgegrasp::test_support {

inline std::string golden_dir() {
  return std::string(EDGEGRASP_SOURCE_DIR) + "/models/golden/";
}

inline std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct GoldenVector {
  std::string name;
  std::int32_t height = 0, width = 0;
  std::int32_t latent_h = 0, latent_w = 0;
};

// A minimal reader for models/golden/vectors.json as the golden writer lays it out (one key per
// line): enough to follow the file when the vectors are regenerated, no JSON library needed.
struct GoldenIndex {
  std::string model_id;
  std::vector<GoldenVector> vectors;
};

inline GoldenIndex read_golden_index(const std::string& dir) {
  const auto bytes = read_file(dir + "vectors.json");
  const std::string text(bytes.begin(), bytes.end());
  const auto string_after = [&](std::size_t pos) {
    const std::size_t a = text.find('"', text.find(':', pos) + 1);
    return text.substr(a + 1, text.find('"', a + 1) - a - 1);
  };
  const auto ints_after = [&](std::size_t pos, std::size_t count) {
    std::vector<std::int32_t> v;
    std::size_t i = text.find(':', pos) + 1;
    while (v.size() < count && i < text.size()) {
      while (i < text.size() && (text[i] < '0' || text[i] > '9')) ++i;
      std::int32_t x = 0;
      while (i < text.size() && text[i] >= '0' && text[i] <= '9') x = x * 10 + (text[i++] - '0');
      v.push_back(x);
    }
    return v;
  };
  GoldenIndex g;
  g.model_id = string_after(text.find("\"model_id\""));
  for (std::size_t pos = text.find("\"name\""); pos != std::string::npos;
       pos = text.find("\"name\"", pos + 1)) {
    GoldenVector v;
    v.name = string_after(pos);
    v.height = ints_after(text.find("\"height\"", pos), 1).at(0);
    v.width = ints_after(text.find("\"width\"", pos), 1).at(0);
    const auto hwc = ints_after(text.find("\"latent_shape_hwc\"", pos), 3);
    v.latent_h = hwc.at(0);
    v.latent_w = hwc.at(1);
    g.vectors.push_back(v);
  }
  if (g.model_id.size() != 16 || g.vectors.empty())
    throw std::runtime_error("vectors.json unreadable");
  return g;
}

}  // namespace edgegrasp::test_support
