#include "edgegrasp/hal/sim/file_camera.hpp"

#include <algorithm>
#include <fstream>
#include <system_error>

#include "edgegrasp/hal/sim/ppm_image.hpp"

namespace edgegrasp::hal::sim {
namespace {

bool read_file(const std::filesystem::path& path, std::vector<uint8_t>& out, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open " + path.string();
    return false;
  }
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) {
    error = "cannot size " + path.string();
    return false;
  }
  in.seekg(0);
  out.resize(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(out.size()));
  if (!in) {
    error = "short read from " + path.string();
    return false;
  }
  return true;
}

bool is_image(const std::filesystem::path& p) {
  const auto ext = p.extension().string();
  return ext == ".ppm" || ext == ".pgm";
}

}  // namespace

std::unique_ptr<FileCamera> FileCamera::open(const std::filesystem::path& path, const Clock& clock,
                                             bool loop, std::string& error) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
      if (entry.is_regular_file() && is_image(entry.path())) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
  } else if (std::filesystem::is_regular_file(path, ec)) {
    files.push_back(path);
  }
  if (files.empty()) {
    error = "no .ppm/.pgm images at " + path.string();
    return nullptr;
  }
  std::vector<uint8_t> first;
  if (!read_file(files.front(), first, error)) return nullptr;
  PpmHeader header;
  if (!parse_ppm_header(first, header, error)) {
    error = files.front().string() + ": " + error;
    return nullptr;
  }
  return std::unique_ptr<FileCamera>(
      new FileCamera(std::move(files), CameraFormat{header.width, header.height}, clock, loop));
}

CameraResult FileCamera::capture(std::span<uint8_t> rgb, FrameInfo& info) {
  if (rgb.size() < format_.frame_bytes()) return CameraResult::kBufferTooSmall;
  if (next_ >= files_.size()) {
    if (!loop_) return CameraResult::kEndOfStream;
    next_ = 0;
  }
  const std::filesystem::path& path = files_[next_++];
  if (!read_file(path, file_buffer_, last_error_)) return CameraResult::kIoError;
  PpmHeader header;
  if (!parse_ppm_header(file_buffer_, header, last_error_)) {
    last_error_ = path.string() + ": " + last_error_;
    return CameraResult::kFormatError;
  }
  if (header.width != format_.width || header.height != format_.height) {
    last_error_ = path.string() + ": size differs from the first image of the sequence";
    return CameraResult::kFormatError;
  }
  if (!decode_ppm(file_buffer_, header, rgb, last_error_)) return CameraResult::kFormatError;
  info.width = format_.width;
  info.height = format_.height;
  info.sequence = sequence_++;
  info.timestamp = clock_.now();
  return CameraResult::kOk;
}

}  // namespace edgegrasp::hal::sim
