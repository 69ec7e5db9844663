#pragma once
// Test helper: the golden vectors of models/golden/ (see its README.md).

#include <cstdint>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace edgegrasp::edge_fw::test {

inline std::string golden_dir() {
  return std::string(EDGEGRASP_SOURCE_DIR) + "/models/golden/";
}

inline std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct GoldenVector {
  const char* name;
  std::int32_t height, width;
  std::int32_t latent_h, latent_w;
};

// From models/golden/vectors.json (the test also checks the files' sizes against these).
inline constexpr GoldenVector kGoldenVectors[] = {
    {"tiny_29x37", 29, 37, 4, 5},
    {"small_48x64", 48, 64, 6, 8},
    {"paper_210x150", 210, 150, 27, 19},
    {"qvga_240x320", 240, 320, 30, 40},
};

inline constexpr const char* kGoldenModelId = "c1a35082f47a716e";

}  // namespace edgegrasp::edge_fw::test
