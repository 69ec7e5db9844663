#include "edgegrasp/hal/canopen/emcy.hpp"

#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::hal::canopen {

CanFrame emcy_frame(uint8_t node, const Emergency& emcy) {
  CanFrame frame = CanFrame::make(kCobEmcy + node, {0, 0, 0, 0, 0, 0, 0, 0});
  put_u16(frame.data, 0, emcy.error_code);
  frame.data[2] = emcy.error_register;
  for (std::size_t i = 0; i < emcy.manufacturer.size(); ++i)
    frame.data[3 + i] = emcy.manufacturer[i];
  return frame;
}

std::optional<Emergency> parse_emcy(const CanFrame& frame, uint8_t node) {
  if (frame.error() || frame.remote() || frame.extended() || frame.id != kCobEmcy + node ||
      frame.len != 8) {
    return std::nullopt;
  }
  Emergency emcy;
  emcy.error_code = get_u16(frame.data, 0);
  emcy.error_register = frame.data[2];
  for (std::size_t i = 0; i < emcy.manufacturer.size(); ++i)
    emcy.manufacturer[i] = frame.data[3 + i];
  return emcy;
}

}  // namespace edgegrasp::hal::canopen
