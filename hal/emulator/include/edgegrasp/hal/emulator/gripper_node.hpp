#pragma once
// A CANopen CiA 402 gripper slave: NMT slave, SDO server (expedited; segmented upload for the
// strings 0x1008..0x100A), RPDO1/TPDO1 with configurable mapping, heartbeat producer, EMCY
// producer, the drive model, and fault injection through manufacturer objects so `cansend` users
// can trigger faults like the HIL checks do:
//   0x2001 (u16, write): drive fault with this error code (EMCY + Fault state)
//   0x2002 (u8):  1 = heartbeat producer silent (the node keeps working otherwise)
//   0x2003 (u32): object position in counts where closing stalls (0 = no object)
//   0x2004 (u16): SDO accesses to this index are aborted with 0x08000020 (0 = off)
//   0x2005 (u16, write): an error with this EMCY code without a drive fault; it stays active
//                        (0x1001) until 0 is written, which sends EMCY 0x0000
// Errors (CiA 301 §7.2.7): each active error sets bits of 0x1001 (bit 0 always, bit 4 for
// communication errors 0x81xx/0x82xx); raising one sends its EMCY, clearing one sends EMCY 0x0000
// with the register of the errors still active. RPDOs of the wrong length raise 0x8210 (short)
// or 0x8220 (long), are not applied, and clear with the next RPDO of the right length.
#include <cstdint>
#include <string>
#include <vector>

#include "edgegrasp/hal/can_bus.hpp"
#include "edgegrasp/hal/canopen/pdo_mapping.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/canopen/transmitter.hpp"
#include "edgegrasp/hal/clock.hpp"
#include "edgegrasp/hal/emulator/drive_model.hpp"
#include "edgegrasp/hal/emulator/object_dictionary.hpp"

namespace edgegrasp::hal::emulator {

struct NodeConfig {
  uint8_t node_id = 10;
  DriveLimits limits{0, 100000};
  int32_t start_position = 10000;
  uint32_t profile_velocity = 50000;  ///< counts/s until the master writes 0x6081
  int32_t object_position = 0;        ///< 0x2003 default
  uint16_t heartbeat_ms = 0;          ///< 0x1017 default (CiA 301: 0 = off until configured)
  /// Minimum spacing of event-driven TPDOs (0x1800:3 default, in 100 µs units): 10 ms.
  uint16_t tpdo_inhibit_100us = 100;
};

class GripperNode {
 public:
  GripperNode(CanBus& bus, NodeConfig config);

  /// The node's object dictionary at power-on for `config`: what SDO answers and the EDS lists.
  static ObjectDictionary make_object_dictionary(const NodeConfig& config);

  /// Power-on: boot-up message, pre-operational.
  void boot(TimePoint now);
  /// Handles one received frame.
  void on_frame(const CanFrame& frame, TimePoint now);
  /// Advances motion, heartbeat and TPDO timers.
  void tick(TimePoint now);
  /// Drains `bus` and ticks once: one step of the node's main loop.
  void step(TimePoint now);

  /// A local write (the device's own panel / the emulator's timed fault injection), with the
  /// same checks and side effects as an SDO download. Returns the SDO abort code, 0 on success.
  uint32_t local_write(uint16_t index, uint8_t sub, uint32_t value, TimePoint now) {
    return write(index, sub, value, 0, false, now);
  }

  canopen::NmtState nmt_state() const { return nmt_; }
  const DriveModel& drive() const { return drive_; }
  ObjectDictionary& od() { return od_; }
  uint64_t sdo_requests() const { return sdo_requests_; }

 private:
  void reset_communication(TimePoint now);
  void handle_nmt(const CanFrame& frame, TimePoint now);
  void handle_sdo(const CanFrame& frame, TimePoint now);
  void handle_rpdo(const CanFrame& frame, TimePoint now);
  /// SDO/RPDO write path with all checks; returns an abort code, 0 on success.
  uint32_t write(uint16_t index, uint8_t sub, uint32_t value, uint8_t size, bool from_pdo,
                 TimePoint now);
  uint32_t read(uint16_t index, uint8_t sub, uint32_t& value, uint8_t& size);
  /// Answers an upload segment request of the segmented upload in `segment_`.
  void upload_segment(const CanFrame& req, CanFrame& resp);
  uint32_t check_mapping(uint16_t map_index, uint8_t count) const;
  std::vector<canopen::PdoEntry> mapping(uint16_t map_index) const;
  void send_emcy(uint16_t code, TimePoint now);
  /// Makes `code` the active error of `slot`; an EMCY for each change (0x0000 when cleared).
  void set_error(uint16_t& slot, uint16_t code, TimePoint now);
  uint8_t error_register() const;
  void sync_drive_objects();
  void send_tpdo_if_due(TimePoint now);

  canopen::Transmitter tx_;
  NodeConfig config_;
  ObjectDictionary od_;
  DriveModel drive_;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  TimePoint last_heartbeat_{};
  TimePoint last_tpdo_{};
  std::vector<uint32_t> last_tpdo_values_;
  bool tpdo_sent_once_ = false;
  uint64_t sdo_requests_ = 0;
  // The segmented upload in progress (VISIBLE_STRING objects longer than 4 bytes).
  struct Segment {
    bool active = false;
    uint16_t index = 0;
    uint8_t sub = 0;
    std::string data;
    std::size_t pos = 0;
    bool toggle = false;
  };
  Segment segment_;
  // Active errors by source (EMCY code, 0 = none).
  uint16_t drive_error_ = 0;
  uint16_t pdo_error_ = 0;
  uint16_t injected_error_ = 0;
};

}  // namespace edgegrasp::hal::emulator
