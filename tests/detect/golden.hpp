#pragma once
// Reads the golden tensors training/detector/export.py writes to tests/data/detector/golden:
// manifest.txt lists "<name> <dims...>", each tensor is <name>.f32 (little-endian float32).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace golden {

struct Tensor {
  std::vector<std::int64_t> shape;
  std::vector<float> data;
};

inline std::filesystem::path dir() {
  return std::filesystem::path(EDGEGRASP_TEST_DATA_DIR) / "detector" / "golden";
}

inline std::map<std::string, Tensor> load_all() {
  std::ifstream manifest(dir() / "manifest.txt");
  if (!manifest) throw std::runtime_error("golden manifest missing; run training.detector.export");
  std::map<std::string, Tensor> out;
  std::string line;
  while (std::getline(manifest, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string name;
    in >> name;
    Tensor t;
    std::int64_t d = 0;
    std::int64_t count = 1;
    while (in >> d) {
      t.shape.push_back(d);
      count *= d;
    }
    t.data.resize(static_cast<std::size_t>(count));
    std::ifstream f(dir() / (name + ".f32"), std::ios::binary);
    f.read(reinterpret_cast<char*>(t.data.data()), static_cast<std::streamsize>(count * 4));
    if (!f) throw std::runtime_error("golden tensor " + name + " is short");
    out[name] = std::move(t);
  }
  return out;
}

}  // namespace golden
