#pragma once
// Emergency objects (CiA 301 §7.2.7): 8 bytes, error code (u16), error register (u8), 5 bytes
// manufacturer-specific. Error code 0x0000 announces "error reset / no error".
#include <array>
#include <cstdint>
#include <optional>

#include "edgegrasp/hal/can_frame.hpp"

namespace edgegrasp::hal::canopen {

struct Emergency {
  uint16_t error_code = 0;
  uint8_t error_register = 0;
  std::array<uint8_t, 5> manufacturer{};
};

CanFrame emcy_frame(uint8_t node, const Emergency& emcy);
/// The emergency in `frame` if it is node's EMCY with 8 bytes; nullopt otherwise.
std::optional<Emergency> parse_emcy(const CanFrame& frame, uint8_t node);

// Error codes used by the gripper (CiA 301 / CiA 402 error code classes).
inline constexpr uint16_t kEmcyNoError = 0x0000;
inline constexpr uint16_t kEmcyGeneric = 0x1000;
inline constexpr uint16_t kEmcyOverCurrent = 0x2310;  // continuous over-current
inline constexpr uint16_t kEmcyOverTemperature = 0x4210;
inline constexpr uint16_t kEmcyFollowingError = 0x8611;

}  // namespace edgegrasp::hal::canopen
