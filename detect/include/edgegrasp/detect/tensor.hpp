#pragma once
// A dense float32 tensor, row-major (NCHW for images), owned by the caller: what the detector's
// graphs take and give on every inference library (the server's backends, the edge's LOCAL
// scheme). Backends read inputs in place and write outputs into fresh tensors.
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace edgegrasp::detect {

struct Tensor {
  std::vector<std::int64_t> shape;
  std::vector<float> data;

  Tensor() = default;
  explicit Tensor(std::vector<std::int64_t> s)
      : shape(std::move(s)), data(static_cast<std::size_t>(element_count(shape))) {}

  static std::int64_t element_count(const std::vector<std::int64_t>& s) {
    return std::accumulate(s.begin(), s.end(), std::int64_t{1}, std::multiplies<>());
  }
  [[nodiscard]] std::size_t size() const { return data.size(); }
  [[nodiscard]] std::string shape_string() const {
    std::string out = "[";
    for (std::size_t i = 0; i < shape.size(); ++i) {
      if (i > 0) out += ',';
      out += std::to_string(shape[i]);
    }
    return out + "]";
  }
};

}  // namespace edgegrasp::detect
