#pragma once
// A classic CAN 2.0 frame (up to 8 data bytes) as the HAL passes it around, plus the candump
// text form used by logs, tools and tests.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal {

struct CanFrame {
  static constexpr uint32_t kStdIdMask = 0x7FF;
  static constexpr uint32_t kExtIdMask = 0x1FFF'FFFF;
  static constexpr uint8_t kMaxLen = 8;

  enum Flags : uint8_t {
    kExtended = 1U << 0,  ///< 29-bit identifier
    kRemote = 1U << 1,    ///< remote transmission request (no data)
    kError = 1U << 2,     ///< error frame reported by the controller; `id` holds the error class
  };

  uint32_t id = 0;  ///< 11 or 29 bit identifier (or the CAN_ERR_* class bits for error frames)
  uint8_t len = 0;  ///< 0..8
  uint8_t flags = 0;
  std::array<uint8_t, kMaxLen> data{};
  /// Reception time in the bus's clock domain (monotonic); zero for frames built to be sent.
  TimePoint timestamp{};

  bool extended() const { return (flags & kExtended) != 0; }
  bool remote() const { return (flags & kRemote) != 0; }
  bool error() const { return (flags & kError) != 0; }

  /// Builds a standard data frame; bytes beyond 8 are dropped (callers pass at most 8).
  static CanFrame make(uint32_t id, std::initializer_list<uint8_t> bytes);
};

/// Identity and payload equality (timestamps are ignored).
bool operator==(const CanFrame& a, const CanFrame& b);

/// candump/cansend text: "123#DEADBEEF", "12345678#00", "123#R", error frames "20000004#..."
/// with the CAN_ERR_FLAG id as candump prints them.
std::string to_string(const CanFrame& frame);

/// Parses the cansend form ("123#11223344", "1F334455#", "123#R"); nullopt on malformed text.
std::optional<CanFrame> parse_can_frame(std::string_view text);

}  // namespace edgegrasp::hal
