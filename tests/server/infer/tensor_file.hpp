#pragma once
// Reads the tensor files make_tiny_models.py writes: u32 ndim, u32 dims[ndim], float32 data.
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

#include "edgegrasp/server/infer/tensor.hpp"

namespace edgegrasp::test {

inline server::infer::Tensor read_tensor_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::uint32_t ndim = 0;
  in.read(reinterpret_cast<char*>(&ndim), 4);
  std::vector<std::int64_t> shape;
  for (std::uint32_t i = 0; i < ndim; ++i) {
    std::uint32_t d = 0;
    in.read(reinterpret_cast<char*>(&d), 4);
    shape.push_back(d);
  }
  server::infer::Tensor t(shape);
  in.read(reinterpret_cast<char*>(t.data.data()), static_cast<std::streamsize>(t.size() * 4));
  if (!in) throw std::runtime_error("short tensor file " + path);
  return t;
}

inline float max_abs_diff(const server::infer::Tensor& a, const server::infer::Tensor& b) {
  if (a.shape != b.shape) return 1e30f;
  float m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a.data[i] - b.data[i]));
  return m;
}

}  // namespace edgegrasp::test
