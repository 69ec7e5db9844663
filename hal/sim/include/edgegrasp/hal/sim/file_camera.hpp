#pragma once
// A camera that replays an image sequence (PPM/PGM files) as frames, timestamped by a Clock.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "edgegrasp/hal/camera.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::sim {

class FileCamera final : public Camera {
 public:
  /// Opens `path`: one .ppm/.pgm file, or a folder whose .ppm/.pgm files play in name order.
  /// All images must have the size of the first. Returns nullptr with `error` set otherwise.
  static std::unique_ptr<FileCamera> open(const std::filesystem::path& path, const Clock& clock,
                                          bool loop, std::string& error);

  CameraFormat format() const override { return format_; }
  /// Reads and decodes the next file. A file that fails to decode returns kFormatError and is
  /// skipped (the next call moves on); the end of a non-looping sequence returns kEndOfStream.
  CameraResult capture(std::span<uint8_t> rgb, FrameInfo& info) override;
  const std::string& last_error() const { return last_error_; }

 private:
  FileCamera(std::vector<std::filesystem::path> files, CameraFormat format, const Clock& clock,
             bool loop)
      : files_(std::move(files)), format_(format), clock_(clock), loop_(loop) {}

  std::vector<std::filesystem::path> files_;
  CameraFormat format_;
  const Clock& clock_;
  bool loop_;
  std::size_t next_ = 0;
  uint64_t sequence_ = 0;
  std::vector<uint8_t> file_buffer_;  // reused: one allocation per distinct file size
  std::string last_error_;
};

}  // namespace edgegrasp::hal::sim
