#include "edgegrasp/hal/linux/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "edgegrasp/hal/linux/yuyv_to_rgb.hpp"

namespace edgegrasp::hal::linuxhal {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r = 0;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

std::string errno_text(const char* what) {
  return std::string(what) + ": " + std::strerror(errno);
}

bool offers(int fd, uint32_t fourcc) {
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; xioctl(fd, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) {
    if (desc.pixelformat == fourcc) return true;
  }
  return false;
}

}  // namespace

std::unique_ptr<V4l2Camera> V4l2Camera::open(const std::string& device, const V4l2Options& options,
                                             const Clock& clock, std::string& error) {
  const int fd = ::open(device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = errno_text(("open " + device).c_str());
    return nullptr;
  }
  std::unique_ptr<V4l2Camera> cam(new V4l2Camera(fd, clock));
  cam->timeout_ms_ = options.timeout_ms;

  v4l2_capability cap{};
  if (xioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) {
    error = device + " is not a V4L2 device";
    return nullptr;
  }
  const uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    error = device + " cannot stream video capture";
    return nullptr;
  }
  cam->driver_ = reinterpret_cast<const char*>(cap.driver);

  const bool yuyv = offers(fd, V4L2_PIX_FMT_YUYV);
  const bool mjpeg = MjpegDecoder::available() && offers(fd, V4L2_PIX_FMT_MJPEG);
  if (!yuyv && !mjpeg) {
    error = device + " offers neither YUYV nor MJPEG" +
            (MjpegDecoder::available() ? "" : " (MJPEG support not built)");
    return nullptr;
  }
  const bool use_mjpeg = mjpeg && (options.prefer_mjpeg || !yuyv);
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = options.width;
  fmt.fmt.pix.height = options.height;
  fmt.fmt.pix.pixelformat = use_mjpeg ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd, VIDIOC_S_FMT, &fmt) != 0) {
    error = errno_text("VIDIOC_S_FMT");
    return nullptr;
  }
  if (fmt.fmt.pix.pixelformat != (use_mjpeg ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV) ||
      (fmt.fmt.pix.width % 2) != 0) {
    error = device + " did not accept the pixel format";
    return nullptr;
  }
  cam->pixel_format_ = use_mjpeg ? PixelFormat::kMjpeg : PixelFormat::kYuyv;
  cam->format_ = CameraFormat{fmt.fmt.pix.width, fmt.fmt.pix.height};
  cam->stride_ = fmt.fmt.pix.bytesperline != 0 ? fmt.fmt.pix.bytesperline : fmt.fmt.pix.width * 2U;

  v4l2_requestbuffers req{};
  req.count = options.buffers < 2 ? 2 : (options.buffers > 16 ? 16 : options.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd, VIDIOC_REQBUFS, &req) != 0 || req.count < 2) {
    error = errno_text("VIDIOC_REQBUFS (mmap)");
    return nullptr;
  }
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd, VIDIOC_QUERYBUF, &buf) != 0) {
      error = errno_text("VIDIOC_QUERYBUF");
      return nullptr;
    }
    void* data = mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
                      static_cast<off_t>(buf.m.offset));
    if (data == MAP_FAILED) {
      error = errno_text("mmap");
      return nullptr;
    }
    cam->buffers_.push_back({data, buf.length});
    if (xioctl(fd, VIDIOC_QBUF, &buf) != 0) {
      error = errno_text("VIDIOC_QBUF");
      return nullptr;
    }
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_STREAMON, &type) != 0) {
    error = errno_text("VIDIOC_STREAMON");
    return nullptr;
  }
  cam->streaming_ = true;
  return cam;
}

V4l2Camera::~V4l2Camera() {
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  for (const Mapping& m : buffers_) munmap(m.data, m.length);
  if (fd_ >= 0) ::close(fd_);
}

CameraResult V4l2Camera::capture(std::span<uint8_t> rgb, FrameInfo& info) {
  if (rgb.size() < format_.frame_bytes()) return CameraResult::kBufferTooSmall;
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms_);
  if (ready == 0) return CameraResult::kTimeout;
  if (ready < 0) {
    if (errno == EINTR) return CameraResult::kTimeout;
    last_error_ = errno_text("poll");
    return CameraResult::kIoError;
  }
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &buf) != 0) {
    if (errno == EAGAIN) return CameraResult::kTimeout;
    last_error_ = errno_text("VIDIOC_DQBUF");
    return CameraResult::kIoError;
  }
  CameraResult result = CameraResult::kOk;
  if (buf.index >= buffers_.size()) {
    last_error_ = "driver returned an unknown buffer index";
    return CameraResult::kIoError;
  }
  const std::span<const uint8_t> data(
      static_cast<const uint8_t*>(buffers_[buf.index].data),
      std::min<std::size_t>(buf.bytesused, buffers_[buf.index].length));
  if ((buf.flags & V4L2_BUF_FLAG_ERROR) != 0) {
    last_error_ = "driver flagged the frame as corrupt";
    result = CameraResult::kFormatError;
  } else if (pixel_format_ == PixelFormat::kYuyv) {
    if (!yuyv_to_rgb(data, format_.width, format_.height, stride_, rgb)) {
      last_error_ = "short YUYV frame (" + std::to_string(data.size()) + " bytes)";
      result = CameraResult::kFormatError;
    }
  } else if (!mjpeg_.decode(data, format_.width, format_.height, rgb, last_error_)) {
    result = CameraResult::kFormatError;
  }
  if (result == CameraResult::kOk) {
    info.width = format_.width;
    info.height = format_.height;
    info.sequence = buf.sequence;
    if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
      info.timestamp = TimePoint{std::chrono::seconds(buf.timestamp.tv_sec) +
                                 std::chrono::microseconds(buf.timestamp.tv_usec)};
    } else {
      info.timestamp = clock_.now();
    }
  }
  if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) {
    last_error_ = errno_text("VIDIOC_QBUF");
    return CameraResult::kIoError;
  }
  return result;
}

}  // namespace edgegrasp::hal::linuxhal
