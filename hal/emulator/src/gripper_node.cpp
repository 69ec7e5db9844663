#include "edgegrasp/hal/emulator/gripper_node.hpp"

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/emcy.hpp"
#include "edgegrasp/hal/canopen/nmt.hpp"

namespace edgegrasp::hal::emulator {

namespace co = canopen;
namespace cia402 = canopen::cia402;

namespace {
constexpr uint16_t kInjectFault = 0x2001;
constexpr uint16_t kSilentHeartbeat = 0x2002;
constexpr uint16_t kObjectPosition = 0x2003;
constexpr uint16_t kAbortIndex = 0x2004;
constexpr uint16_t kInjectEmcy = 0x2005;
constexpr uint32_t kAbortLocalControl = 0x0800'0020;
constexpr uint16_t kEmcyPdoLength = 0x8210;  // PDO not processed due to length error

bool is_mapping(uint16_t index) {
  return (index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03);
}
bool is_pdo_comm(uint16_t index) {
  return (index >= 0x1400 && index <= 0x1403) || (index >= 0x1800 && index <= 0x1803);
}
}  // namespace

GripperNode::GripperNode(CanBus& bus, NodeConfig config)
    : tx_(bus, 256), config_(config), drive_(config.limits, config.start_position) {
  build_od();
}

void GripperNode::build_od() {
  const uint8_t n = config_.node_id;
  od_.add(0x1000, 0, 4, Access::kConst, 0x0002'0192);  // CiA 402, servo drive
  od_.add(0x1001, 0, 1, Access::kReadOnly, 0);
  od_.add(0x1017, 0, 2, Access::kReadWrite, config_.heartbeat_ms);
  od_.add(0x1018, 0, 1, Access::kConst, 4);
  od_.add(0x1018, 1, 4, Access::kConst, 0x0000'0E6A);  // vendor id (ours, unregistered)
  od_.add(0x1018, 2, 4, Access::kConst, 0x0000'0402);
  od_.add(0x1018, 3, 4, Access::kConst, 0x0001'0000);
  od_.add(0x1018, 4, 4, Access::kConst, 0x0000'0001);
  od_.add(0x1400, 0, 1, Access::kConst, 2);
  od_.add(0x1400, 1, 4, Access::kReadWrite, 0x200U + n);
  od_.add(0x1400, 2, 1, Access::kReadWrite, 0xFF);
  od_.add(0x1600, 0, 1, Access::kReadWrite, 1);
  od_.add(0x1600, 1, 4, Access::kReadWrite, 0x6040'0010);
  for (uint8_t s = 2; s <= 8; ++s) od_.add(0x1600, s, 4, Access::kReadWrite, 0);
  od_.add(0x1800, 0, 1, Access::kConst, 5);
  od_.add(0x1800, 1, 4, Access::kReadWrite, 0x180U + n);
  od_.add(0x1800, 2, 1, Access::kReadWrite, 0xFF);
  od_.add(0x1800, 3, 2, Access::kReadWrite, config_.tpdo_inhibit_100us);
  od_.add(0x1800, 5, 2, Access::kReadWrite, 0);
  od_.add(0x1A00, 0, 1, Access::kReadWrite, 1);
  od_.add(0x1A00, 1, 4, Access::kReadWrite, 0x6041'0010);
  for (uint8_t s = 2; s <= 8; ++s) od_.add(0x1A00, s, 4, Access::kReadWrite, 0);
  od_.add(kInjectFault, 0, 2, Access::kWriteOnly, 0);
  od_.add(kSilentHeartbeat, 0, 1, Access::kReadWrite, 0);
  od_.add(kObjectPosition, 0, 4, Access::kReadWrite,
          static_cast<uint32_t>(config_.object_position));
  od_.add(kAbortIndex, 0, 2, Access::kReadWrite, 0);
  od_.add(kInjectEmcy, 0, 2, Access::kWriteOnly, 0);
  od_.add(cia402::kErrorCode, 0, 2, Access::kReadOnly, 0, true);
  od_.add(cia402::kControlword, 0, 2, Access::kReadWrite, 0, true);
  od_.add(cia402::kStatusword, 0, 2, Access::kReadOnly, 0, true);
  od_.add(cia402::kModesOfOperation, 0, 1, Access::kReadWrite, 0, true);
  od_.add(cia402::kModesDisplay, 0, 1, Access::kReadOnly, 0, true);
  od_.add(cia402::kPositionActual, 0, 4, Access::kReadOnly, 0, true);
  od_.add(cia402::kMaxTorque, 0, 2, Access::kReadWrite, 1000, true);
  od_.add(cia402::kTargetPosition, 0, 4, Access::kReadWrite, 0, true);
  od_.add(cia402::kProfileVelocity, 0, 4, Access::kReadWrite, config_.profile_velocity, true);
}

void GripperNode::boot(TimePoint now) {
  od_.reset(0x1000, 0xFFFF);
  drive_.reset(config_.start_position);
  drive_.set_object_position(config_.object_position);
  reset_communication(now);
}

void GripperNode::reset_communication(TimePoint now) {
  od_.reset(0x1000, 0x1FFF);
  tpdo_sent_once_ = false;
  last_tpdo_values_.clear();
  (void)tx_.send(co::heartbeat_frame(config_.node_id, co::NmtState::kBootUp));
  nmt_ = co::NmtState::kPreOperational;
  last_heartbeat_ = now;
  sync_drive_objects();
}

void GripperNode::step(TimePoint now) {
  CanFrame frame;
  for (int i = 0; i < 256 && tx_.bus().receive(frame) == CanResult::kOk; ++i) on_frame(frame, now);
  tick(now);
}

void GripperNode::on_frame(const CanFrame& frame, TimePoint now) {
  if (frame.error() || frame.extended() || frame.remote()) return;
  const uint8_t n = config_.node_id;
  if (frame.id == co::kCobNmt) {
    handle_nmt(frame, now);
  } else if (frame.id == co::kCobSdoRx + n) {
    if (nmt_ != co::NmtState::kStopped) handle_sdo(frame, now);
  } else if (nmt_ == co::NmtState::kOperational) {
    handle_rpdo(frame, now);
  }
}

void GripperNode::handle_nmt(const CanFrame& frame, TimePoint now) {
  if (frame.len != 2 || (frame.data[1] != 0 && frame.data[1] != config_.node_id)) return;
  const co::NmtState before = nmt_;
  switch (static_cast<co::NmtCommand>(frame.data[0])) {
    case co::NmtCommand::kStart:
      nmt_ = co::NmtState::kOperational;
      break;
    case co::NmtCommand::kStop:
      nmt_ = co::NmtState::kStopped;
      break;
    case co::NmtCommand::kEnterPreOperational:
      nmt_ = co::NmtState::kPreOperational;
      break;
    case co::NmtCommand::kResetNode:
      boot(now);
      return;
    case co::NmtCommand::kResetCommunication:
      drive_.quick_stop();
      reset_communication(now);
      return;
    default:
      return;
  }
  // Communication loss behaviour: leaving OPERATIONAL quick-stops the drive.
  if (before == co::NmtState::kOperational && nmt_ != co::NmtState::kOperational)
    drive_.quick_stop();
  if (nmt_ == co::NmtState::kOperational && before != co::NmtState::kOperational) {
    tpdo_sent_once_ = false;  // send the current state on entering OPERATIONAL
  }
  (void)now;
}

void GripperNode::handle_sdo(const CanFrame& req, TimePoint now) {
  ++sdo_requests_;
  CanFrame resp = CanFrame::make(co::kCobSdoTx + config_.node_id, {0, 0, 0, 0, 0, 0, 0, 0});
  if (req.len != 8) return;  // not a valid SDO request: a real node ignores it
  const uint8_t cs = req.data[0];
  const uint16_t index = co::get_u16(req.data, 1);
  const uint8_t sub = req.data[3];
  resp.data[1] = req.data[1];
  resp.data[2] = req.data[2];
  resp.data[3] = sub;
  if (cs == co::kSdoAbort) return;  // the client gave up; nothing to answer
  uint32_t abort = 0;
  const uint16_t abort_index = static_cast<uint16_t>(od_.get(kAbortIndex));
  if (abort_index != 0 && index == abort_index) {
    abort = kAbortLocalControl;
  } else if ((cs & 0xE0) == 0x20) {  // download initiate
    if ((cs & 0x02) == 0) {
      abort = co::kAbortCommand;  // segmented download: not supported by this node
    } else {
      const uint8_t size = (cs & 0x01) != 0 ? static_cast<uint8_t>(4 - ((cs >> 2) & 0x03)) : 0;
      abort = write(index, sub, co::get_u32(req.data, 4), size, false, now);
      if (abort == 0) resp.data[0] = co::kSdoDownloadResponse;
    }
  } else if ((cs & 0xE0) == 0x40) {  // upload initiate
    uint32_t value = 0;
    uint8_t size = 0;
    abort = read(index, sub, value, size);
    if (abort == 0) {
      resp.data[0] = static_cast<uint8_t>(co::kSdoUploadExpedited | ((4 - size) << 2));
      co::put_u32(resp.data, 4, value);
    }
  } else {
    abort = co::kAbortCommand;
  }
  if (abort != 0) {
    resp.data[0] = co::kSdoAbort;
    co::put_u32(resp.data, 4, abort);
  }
  (void)tx_.send(resp);
}

uint32_t GripperNode::read(uint16_t index, uint8_t sub, uint32_t& value, uint8_t& size) {
  const OdEntry* e = od_.find(index, sub);
  if (e == nullptr) return od_.has_index(index) ? co::kAbortNoSubindex : co::kAbortNoObject;
  if (e->access == Access::kWriteOnly) return co::kAbortWriteOnly;
  value = e->value;
  size = e->size;
  return 0;
}

uint32_t GripperNode::write(uint16_t index, uint8_t sub, uint32_t value, uint8_t size,
                            bool from_pdo, TimePoint now) {
  OdEntry* e = od_.find(index, sub);
  if (e == nullptr) return od_.has_index(index) ? co::kAbortNoSubindex : co::kAbortNoObject;
  if (e->access == Access::kReadOnly || e->access == Access::kConst) return co::kAbortReadOnly;
  if (size != 0 && size != e->size) return co::kAbortLength;
  if (e->size < 4) value &= (1U << (8U * e->size)) - 1U;

  // PDO parameters: the mapping only changes while the PDO is disabled (CiA 301 §7.4.8).
  if (is_mapping(index)) {
    const uint16_t comm = static_cast<uint16_t>(index - 0x200);
    if ((od_.get(comm, 1) & co::kPdoCobIdInvalid) == 0) return co::kAbortDeviceState;
    if (sub == 0) {
      if (value > 8) return co::kAbortValueRange;
      if (const uint32_t a = check_mapping(index, static_cast<uint8_t>(value)); a != 0) return a;
    } else {
      if (od_.get(index, 0) != 0) return co::kAbortDeviceState;
      const co::PdoEntry m = co::PdoEntry::decode(value);
      const OdEntry* target = od_.find(m.index, m.sub);
      if (target == nullptr) return co::kAbortNoObject;
      if (!target->mappable || m.bits != target->size * 8U) return co::kAbortNotMappable;
    }
  }
  if (is_pdo_comm(index) && sub == 1) {
    const uint32_t current = od_.get(index, 1);
    const bool valid_now = (current & co::kPdoCobIdInvalid) == 0;
    const bool valid_new = (value & co::kPdoCobIdInvalid) == 0;
    if (valid_now && valid_new && value != current) return co::kAbortValueRange;
    if ((value & 0x7FF) == 0 || (value & 0x2000'0000U) != 0) return co::kAbortValueRange;
  }
  if (index == cia402::kModesOfOperation &&
      static_cast<int8_t>(value) != cia402::kModeProfilePosition) {
    return co::kAbortValueRange;  // this gripper implements profile position only
  }
  if (index == cia402::kMaxTorque && value > 1000) return co::kAbortValueRange;
  if (index == 0x1017 && !from_pdo) last_heartbeat_ = now;

  e->value = value;
  if (index == cia402::kControlword) {
    drive_.write_controlword(static_cast<uint16_t>(value),
                             static_cast<int32_t>(od_.get(cia402::kTargetPosition)));
  } else if (index == kInjectFault && value != 0) {
    drive_.inject_fault(static_cast<uint16_t>(value));
    send_emcy(static_cast<uint16_t>(value), now);
  } else if (index == kInjectEmcy && value != 0) {
    send_emcy(static_cast<uint16_t>(value), now);
  } else if (index == kObjectPosition) {
    drive_.set_object_position(static_cast<int32_t>(value));
  }
  sync_drive_objects();
  return 0;
}

uint32_t GripperNode::check_mapping(uint16_t map_index, uint8_t count) const {
  uint32_t bits = 0;
  for (uint8_t s = 1; s <= count; ++s) {
    const co::PdoEntry m = co::PdoEntry::decode(od_.get(map_index, s));
    if (od_.find(m.index, m.sub) == nullptr) return co::kAbortNoObject;
    bits += m.bits;
  }
  return bits > 64 ? co::kAbortMappingLength : 0;
}

std::vector<co::PdoEntry> GripperNode::mapping(uint16_t map_index) const {
  std::vector<co::PdoEntry> entries;
  const uint32_t count = od_.get(map_index, 0);
  for (uint8_t s = 1; s <= count; ++s)
    entries.push_back(co::PdoEntry::decode(od_.get(map_index, s)));
  return entries;
}

void GripperNode::handle_rpdo(const CanFrame& frame, TimePoint now) {
  const uint32_t cob = od_.get(0x1400, 1);
  if ((cob & co::kPdoCobIdInvalid) != 0 || frame.id != (cob & 0x7FF)) return;
  const auto entries = mapping(0x1600);
  std::vector<uint32_t> values(entries.size());
  if (!co::unpack_pdo(frame, entries, values)) {
    send_emcy(kEmcyPdoLength, now);
    return;
  }
  // Write the non-controlword objects first so the controlword sees the new target.
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].index != cia402::kControlword) {
      (void)write(entries[i].index, entries[i].sub, values[i], 0, true, now);
    }
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].index == cia402::kControlword) {
      (void)write(entries[i].index, entries[i].sub, values[i], 0, true, now);
    }
  }
}

void GripperNode::send_emcy(uint16_t code, TimePoint /*now*/) {
  const uint8_t reg = code == 0 ? 0 : 0x01;  // bit 0: generic error
  od_.set(0x1001, 0, reg);
  co::Emergency e;
  e.error_code = code;
  e.error_register = reg;
  (void)tx_.send(co::emcy_frame(config_.node_id, e));
}

void GripperNode::sync_drive_objects() {
  od_.set(cia402::kStatusword, 0, drive_.statusword());
  od_.set(cia402::kPositionActual, 0, static_cast<uint32_t>(drive_.position()));
  od_.set(cia402::kErrorCode, 0, drive_.error_code());
  od_.set(cia402::kModesDisplay, 0, od_.get(cia402::kModesOfOperation));
}

void GripperNode::tick(TimePoint now) {
  (void)tx_.flush();
  drive_.tick(now, od_.get(cia402::kProfileVelocity));
  if (drive_.take_fault_cleared()) send_emcy(co::kEmcyNoError, now);
  sync_drive_objects();
  const auto period = std::chrono::milliseconds(od_.get(0x1017));
  if (period.count() > 0 && od_.get(kSilentHeartbeat) == 0 && now - last_heartbeat_ >= period) {
    (void)tx_.send(co::heartbeat_frame(config_.node_id, nmt_));
    last_heartbeat_ = now;
  }
  if (nmt_ == co::NmtState::kOperational) send_tpdo_if_due(now);
}

void GripperNode::send_tpdo_if_due(TimePoint now) {
  const uint32_t cob = od_.get(0x1800, 1);
  if ((cob & co::kPdoCobIdInvalid) != 0) return;
  const auto entries = mapping(0x1A00);
  std::vector<uint32_t> values;
  for (const auto& m : entries) values.push_back(od_.get(m.index, m.sub));
  const auto inhibit = std::chrono::microseconds(100 * od_.get(0x1800, 3));
  const auto timer = std::chrono::milliseconds(od_.get(0x1800, 5));
  const bool changed = !tpdo_sent_once_ || values != last_tpdo_values_;
  const bool timer_due = timer.count() > 0 && now - last_tpdo_ >= timer;
  if (!(changed && (!tpdo_sent_once_ || now - last_tpdo_ >= inhibit)) && !timer_due) return;
  if (tx_.send(co::pack_pdo(cob & 0x7FF, entries, values))) {
    last_tpdo_ = now;
    last_tpdo_values_ = values;
    tpdo_sent_once_ = true;
  }
}

}  // namespace edgegrasp::hal::emulator
