#include "edgegrasp/hal/can_frame.hpp"

#include <algorithm>
#include <cstdio>

namespace edgegrasp::hal {
namespace {

constexpr uint32_t kCanErrFlag = 0x2000'0000;  // linux/can.h CAN_ERR_FLAG, as candump prints it

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

CanFrame CanFrame::make(uint32_t id, std::initializer_list<uint8_t> bytes) {
  CanFrame frame;
  frame.id = id & kStdIdMask;
  frame.len = static_cast<uint8_t>(std::min<std::size_t>(bytes.size(), kMaxLen));
  std::copy_n(bytes.begin(), frame.len, frame.data.begin());
  return frame;
}

bool operator==(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.len == b.len && a.flags == b.flags &&
         std::equal(a.data.begin(), a.data.begin() + a.len, b.data.begin());
}

std::string to_string(const CanFrame& frame) {
  char buf[48];
  int n = 0;
  if (frame.error()) {
    n = std::snprintf(buf, sizeof buf, "%08X#", frame.id | kCanErrFlag);
  } else if (frame.extended()) {
    n = std::snprintf(buf, sizeof buf, "%08X#", frame.id);
  } else {
    n = std::snprintf(buf, sizeof buf, "%03X#", frame.id);
  }
  std::string out(buf, static_cast<std::size_t>(n));
  if (frame.remote()) {
    out += 'R';
    return out;
  }
  const std::size_t len = std::min<std::size_t>(frame.len, CanFrame::kMaxLen);
  for (std::size_t i = 0; i < len; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", frame.data[i]);
    out += buf;
  }
  return out;
}

std::optional<CanFrame> parse_can_frame(std::string_view text) {
  const auto hash = text.find('#');
  if (hash == std::string_view::npos || hash == 0 || hash > 8) return std::nullopt;
  CanFrame frame;
  uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(text[i]);
    if (v < 0) return std::nullopt;
    id = (id << 4) | static_cast<uint32_t>(v);
  }
  // cansend: three digits mean a standard id, eight an extended one.
  if (hash == 3) {
    if (id > CanFrame::kStdIdMask) return std::nullopt;
  } else if (hash == 8) {
    if (id > CanFrame::kExtIdMask) return std::nullopt;
    frame.flags |= CanFrame::kExtended;
  } else {
    return std::nullopt;
  }
  frame.id = id;
  std::string_view payload = text.substr(hash + 1);
  if (payload == "R" || payload == "r") {
    frame.flags |= CanFrame::kRemote;
    return frame;
  }
  std::size_t len = 0;
  for (std::size_t i = 0; i < payload.size();) {
    if (payload[i] == '.') {  // cansend allows dots between bytes
      ++i;
      continue;
    }
    if (i + 1 >= payload.size() || len >= CanFrame::kMaxLen) return std::nullopt;
    const int hi = hex_value(payload[i]);
    const int lo = hex_value(payload[i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    frame.data[len++] = static_cast<uint8_t>((hi << 4) | lo);
    i += 2;
  }
  frame.len = static_cast<uint8_t>(len);
  return frame;
}

}  // namespace edgegrasp::hal
