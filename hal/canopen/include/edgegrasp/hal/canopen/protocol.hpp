#pragma once
// CiA 301 constants shared by master and slave: function codes, NMT, SDO command specifiers and
// abort codes, plus little-endian helpers (CANopen is little-endian on the wire).
#include <cstdint>
#include <span>
#include <string_view>

namespace edgegrasp::hal::canopen {

// Predefined connection set: COB-ID = function code + node id (1..127).
inline constexpr uint32_t kCobNmt = 0x000;
inline constexpr uint32_t kCobEmcy = 0x080;
inline constexpr uint32_t kCobTpdo1 = 0x180;  // TPDOn = 0x180 + 0x100 * (n - 1)
inline constexpr uint32_t kCobRpdo1 = 0x200;  // RPDOn = 0x200 + 0x100 * (n - 1)
inline constexpr uint32_t kCobSdoTx = 0x580;  // server -> client
inline constexpr uint32_t kCobSdoRx = 0x600;  // client -> server
inline constexpr uint32_t kCobHeartbeat = 0x700;
inline constexpr uint32_t kPdoCobIdInvalid = 0x8000'0000;  // bit 31 of a PDO COB-ID: disabled

inline constexpr uint8_t kMaxNodeId = 127;

enum class NmtCommand : uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

/// Node states as a heartbeat reports them.
enum class NmtState : uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

// SDO command specifiers (first byte).
inline constexpr uint8_t kSdoDownloadExpedited = 0x23;  // | (4 - size) << 2, size indicated
inline constexpr uint8_t kSdoDownloadResponse = 0x60;
inline constexpr uint8_t kSdoUploadRequest = 0x40;
inline constexpr uint8_t kSdoUploadExpedited = 0x43;  // | (4 - size) << 2 when size indicated
inline constexpr uint8_t kSdoAbort = 0x80;

/// Expedited download command byte for 1..4 data bytes: 0x2F, 0x2B, 0x27, 0x23.
constexpr uint8_t sdo_download_command(uint8_t size) {
  return static_cast<uint8_t>(0x23U | ((4U - size) << 2));
}

// SDO abort codes (CiA 301 table 22) that this code emits or interprets.
inline constexpr uint32_t kAbortToggle = 0x0503'0000;
inline constexpr uint32_t kAbortTimeout = 0x0504'0000;
inline constexpr uint32_t kAbortCommand = 0x0504'0001;
inline constexpr uint32_t kAbortOutOfMemory = 0x0504'0005;
inline constexpr uint32_t kAbortUnsupportedAccess = 0x0601'0000;
inline constexpr uint32_t kAbortWriteOnly = 0x0601'0001;
inline constexpr uint32_t kAbortReadOnly = 0x0601'0002;
inline constexpr uint32_t kAbortNoObject = 0x0602'0000;
inline constexpr uint32_t kAbortNotMappable = 0x0604'0041;
inline constexpr uint32_t kAbortMappingLength = 0x0604'0042;
inline constexpr uint32_t kAbortLength = 0x0607'0010;
inline constexpr uint32_t kAbortNoSubindex = 0x0609'0011;
inline constexpr uint32_t kAbortValueRange = 0x0609'0030;
inline constexpr uint32_t kAbortGeneral = 0x0800'0000;
inline constexpr uint32_t kAbortDeviceState = 0x0800'0022;

/// Human-readable meaning of an abort code ("object does not exist"), "unknown" otherwise.
std::string_view sdo_abort_text(uint32_t code);

inline uint16_t get_u16(std::span<const uint8_t> b, std::size_t at) {
  return static_cast<uint16_t>(b[at] | (b[at + 1] << 8));
}
inline uint32_t get_u32(std::span<const uint8_t> b, std::size_t at) {
  return static_cast<uint32_t>(b[at]) | (static_cast<uint32_t>(b[at + 1]) << 8) |
         (static_cast<uint32_t>(b[at + 2]) << 16) | (static_cast<uint32_t>(b[at + 3]) << 24);
}
inline void put_u16(std::span<uint8_t> b, std::size_t at, uint16_t v) {
  b[at] = static_cast<uint8_t>(v);
  b[at + 1] = static_cast<uint8_t>(v >> 8);
}
inline void put_u32(std::span<uint8_t> b, std::size_t at, uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}

}  // namespace edgegrasp::hal::canopen
