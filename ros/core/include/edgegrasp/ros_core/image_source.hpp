#pragma once
// A camera without hardware for a middleware front end: a folder of PPM/PGM images
// (hal::sim::FileCamera) or the synthetic table-top scenes (hal::sim::SceneCamera), as packed
// RGB frames. C++17 and free of the edge library's headers, like edge_client.hpp.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace edgegrasp::ros_core {

struct ImageSourceConfig {
  std::string source = "synthetic";  // "synthetic", or a .ppm/.pgm file or folder of them
  bool loop = true;                  // folder: start again after the last image
  int width = 320, height = 240;     // synthetic
  std::uint64_t seed = 4242;         // synthetic: the scene seed of frame 0
  std::string objects = "1-3";       // synthetic: objects per scene, "A-B"
};

enum class ImageResult : std::uint8_t { kOk, kEnd, kSkipped, kFailed };

class ImageSource {
 public:
  static std::unique_ptr<ImageSource> open(const ImageSourceConfig& config, std::string& error);
  virtual ~ImageSource() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Resizes `rgb` to width x height x 3 and fills it; `sequence` counts delivered frames.
  virtual ImageResult next(std::vector<std::uint8_t>& rgb, std::uint64_t& sequence) = 0;
};

}  // namespace edgegrasp::ros_core
