#pragma once
// The scripted node's side of the gripper tests (tests/hal/canopen): an SDO server for node 0x0A
// that answers uploads from `od` (expedited, 4 bytes), aborts the indices in `aborts` with their
// code and confirms every download; and the frames the default GripperConfig's bring-up sends,
// which the bring-up script's and the driver's tests each expect frame for frame. Needs
// edgegrasp::hal_canopen.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "edgegrasp/hal/can_frame.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::test_support {

struct ScriptedSdoServer {
  // Values the node returns for uploads (device type, modes display, actual position).
  std::map<std::uint16_t, std::uint32_t> od{{0x1000, 0x00020192}, {0x6061, 1}, {0x6064, 10000}};
  std::map<std::uint16_t, std::uint32_t> aborts;  // index -> abort code the node answers with

  // The node's answer to the master's SDO request `req` (to 0x60A); none to an abort.
  std::optional<hal::CanFrame> answer(const hal::CanFrame& req) {
    using namespace hal::canopen;
    if (req.data[0] == kSdoAbort) return std::nullopt;
    const std::uint16_t index = get_u16(req.data, 1);
    hal::CanFrame resp =
        hal::CanFrame::make(0x58A, {0, req.data[1], req.data[2], req.data[3], 0, 0, 0, 0});
    if (auto it = aborts.find(index); it != aborts.end()) {
      resp.data[0] = kSdoAbort;
      put_u32(resp.data, 4, it->second);
    } else if (req.data[0] == kSdoUploadRequest) {
      resp.data[0] = kSdoUploadExpedited;  // 4 bytes, size indicated
      put_u32(resp.data, 4, od[index]);
    } else {
      resp.data[0] = kSdoDownloadResponse;
    }
    return resp;
  }
};

// The default GripperConfig's bring-up for node 0x0A up to NMT start, in candump form.
inline const std::vector<std::string>& gripper_bringup_frames() {
  static const std::vector<std::string> frames{
      "60A#4000100000000000",  // read device type first: nothing changes a node not ours
      "000#800A",              // NMT enter pre-operational
      "60A#2B17100064000000",  // heartbeat 100 ms
      "60A#230014010A020080",
      "60A#2F00160000000000",
      "60A#2300160110004060",
      "60A#2300160220007A60",
      "60A#2F00160002000000",
      "60A#2F001402FF000000",
      "60A#230014010A020000",  // RPDO1 = 6040 + 607A
      "60A#230018018A010080",
      "60A#2F001A0000000000",
      "60A#23001A0110004160",
      "60A#23001A0220006460",
      "60A#2F001A0002000000",
      "60A#2F001802FF000000",
      "60A#2B00180532000000",
      "60A#230018018A010000",  // TPDO1 = 6041 + 6064, timer 50 ms
      "60A#2F60600001000000",  // profile position mode
      "60A#4061600000000000",  // check modes display
      "60A#2381600050C30000",  // profile velocity 50000 counts/s = 0.05 m/s
      "60A#4064600000000000",  // actual position
      "000#010A",              // NMT start
  };
  return frames;
}

}  // namespace edgegrasp::test_support
