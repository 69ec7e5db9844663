#include "edgegrasp/hal/emulator/gripper_node.hpp"

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/emcy.hpp"
#include "edgegrasp/hal/canopen/nmt.hpp"
#include "edgegrasp/hal/emulator/pdo_layout.hpp"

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
constexpr uint16_t kQuickStopOption = 0x605A;
constexpr uint16_t kProfileAcceleration = 0x6083;
constexpr uint16_t kProfileDeceleration = 0x6084;
constexpr uint16_t kSupportedDriveModes = 0x6502;
constexpr uint16_t kEmcyPdoLength = 0x8210;          // PDO not processed due to length error
constexpr uint16_t kEmcyPdoLengthExceeded = 0x8220;  // PDO length exceeded
constexpr uint16_t kErrorRegister = 0x1001;
constexpr uint16_t kCobIdEmcy = 0x1014;
// Error register bits (CiA 301 §7.5.2.2). Bit 0 is set with any error; of the optional class bits
// only communication (bit 4) is reported: the drive-fault codes stay 0x01 as the HIL logs expect.
constexpr uint8_t kErrRegGeneric = 0x01;
constexpr uint8_t kErrRegCommunication = 0x10;

/// The error register bits an active error with this EMCY code sets.
uint8_t register_bits(uint16_t code) {
  if (code == 0) return 0;
  const uint16_t cls = code & 0xFF00;
  const bool communication = cls == 0x8100 || cls == 0x8200;  // CAN / protocol errors
  return static_cast<uint8_t>(kErrRegGeneric | (communication ? kErrRegCommunication : 0));
}

bool is_mapping(uint16_t index) {
  return (index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03);
}
bool is_pdo_comm(uint16_t index) {
  return (index >= 0x1400 && index <= 0x1403) || (index >= 0x1800 && index <= 0x1803);
}
}  // namespace

GripperNode::GripperNode(CanBus& bus, NodeConfig config)
    : tx_(bus, 256),
      config_(config),
      od_(make_object_dictionary(config)),
      drive_(config.limits, config.start_position) {}

namespace {
// "Mapped object N", built by append: GCC 12 at -O3 on armv7 reports a false -Wrestrict for
// `"literal" + std::to_string(n)` (its insert-at-0 path).
std::string mapped_object_name(uint8_t sub) {
  std::string name("Mapped object ");
  name.append(std::to_string(sub));
  return name;
}
}  // namespace

ObjectDictionary GripperNode::make_object_dictionary(const NodeConfig& config) {
  using T = DataType;
  using A = Access;
  ObjectDictionary od;
  const uint8_t n = config.node_id;
  // CiA 301 communication profile: mandatory 0x1000, 0x1001, 0x1017 (heartbeat, no guarding),
  // 0x1018; 0x1014 because this node produces EMCY; 0x1008..0x100A and 0x1200 optional.
  od.add(0x1000, 0, T::kUnsigned32, A::kConst, 0x0002'0192, "Device type");  // 402, servo
  od.add(kErrorRegister, 0, T::kUnsigned8, A::kReadOnly, 0, "Error register");
  od.add_string(0x1008, 0, "Manufacturer device name", "edgegrasp-gripper");
  od.add_string(0x1009, 0, "Manufacturer hardware version", "emulator");
  od.add_string(0x100A, 0, "Manufacturer software version", "1.0");
  od.add(kCobIdEmcy, 0, T::kUnsigned32, A::kReadWrite, co::kCobEmcy + n, "COB-ID EMCY");
  od.add(0x1017, 0, T::kUnsigned16, A::kReadWrite, config.heartbeat_ms, "Producer heartbeat time");
  od.name_object(0x1018, "Identity object");
  od.add(0x1018, 0, T::kUnsigned8, A::kConst, 4, "Highest sub-index supported");
  od.add(0x1018, 1, T::kUnsigned32, A::kConst, 0x0000'0E6A, "Vendor-ID");  // ours, unregistered
  od.add(0x1018, 2, T::kUnsigned32, A::kConst, 0x0000'0402, "Product code");
  od.add(0x1018, 3, T::kUnsigned32, A::kConst, 0x0001'0000, "Revision number");
  od.add(0x1018, 4, T::kUnsigned32, A::kConst, 0x0000'0001, "Serial number");
  od.name_object(0x1200, "SDO server parameter");
  od.add(0x1200, 0, T::kUnsigned8, A::kConst, 2, "Highest sub-index supported");
  od.add(0x1200, 1, T::kUnsigned32, A::kConst, co::kCobSdoRx + n, "COB-ID client to server");
  od.add(0x1200, 2, T::kUnsigned32, A::kConst, co::kCobSdoTx + n, "COB-ID server to client");
  od.name_object(0x1400, "RPDO1 communication parameter");
  od.add(0x1400, 0, T::kUnsigned8, A::kConst, 2, "Highest sub-index supported");
  od.add(0x1400, 1, T::kUnsigned32, A::kReadWrite, co::kCobRpdo1 + n, "COB-ID used by RPDO");
  od.add(0x1400, 2, T::kUnsigned8, A::kReadWrite, 0xFF, "Transmission type");
  od.name_object(0x1600, "RPDO1 mapping parameter");
  od.add(0x1600, 0, T::kUnsigned8, A::kReadWrite, 1, "Number of mapped objects");
  od.add(0x1600, 1, T::kUnsigned32, A::kReadWrite, kRpdo1Signals[0].entry().encoded(),
         "Mapped object 1");
  for (uint8_t s = 2; s <= 8; ++s)
    od.add(0x1600, s, T::kUnsigned32, A::kReadWrite, 0, mapped_object_name(s));
  od.name_object(0x1800, "TPDO1 communication parameter");
  od.add(0x1800, 0, T::kUnsigned8, A::kConst, 5, "Highest sub-index supported");
  od.add(0x1800, 1, T::kUnsigned32, A::kReadWrite, co::kCobTpdo1 + n, "COB-ID used by TPDO");
  od.add(0x1800, 2, T::kUnsigned8, A::kReadWrite, 0xFF, "Transmission type");
  od.add(0x1800, 3, T::kUnsigned16, A::kReadWrite, config.tpdo_inhibit_100us, "Inhibit time");
  od.add(0x1800, 5, T::kUnsigned16, A::kReadWrite, 0, "Event timer");
  od.name_object(0x1A00, "TPDO1 mapping parameter");
  od.add(0x1A00, 0, T::kUnsigned8, A::kReadWrite, 1, "Number of mapped objects");
  od.add(0x1A00, 1, T::kUnsigned32, A::kReadWrite, kTpdo1Signals[0].entry().encoded(),
         "Mapped object 1");
  for (uint8_t s = 2; s <= 8; ++s)
    od.add(0x1A00, s, T::kUnsigned32, A::kReadWrite, 0, mapped_object_name(s));
  // Manufacturer objects: fault injection.
  od.add(kInjectFault, 0, T::kUnsigned16, A::kWriteOnly, 0, "Inject drive fault");
  od.add(kSilentHeartbeat, 0, T::kUnsigned8, A::kReadWrite, 0, "Silence heartbeat");
  od.add(kObjectPosition, 0, T::kUnsigned32, A::kReadWrite,
         static_cast<uint32_t>(config.object_position), "Object position");
  od.add(kAbortIndex, 0, T::kUnsigned16, A::kReadWrite, 0, "Abort SDO index");
  od.add(kInjectEmcy, 0, T::kUnsigned16, A::kWriteOnly, 0, "Inject EMCY");
  // CiA 402 device profile, profile position mode (pp) only. 0x6040, 0x6041 and 0x6502 are
  // mandatory; 0x6060/0x6061 because a mode is selectable; 0x6064, 0x607A, 0x6081, 0x6083 for pp.
  // 0x6083/0x6084 are stored but not modelled: the model reaches its speed at once.
  od.add(cia402::kErrorCode, 0, T::kUnsigned16, A::kReadOnly, 0, "Error code", true);
  od.add(cia402::kControlword, 0, T::kUnsigned16, A::kReadWrite, 0, "Controlword", true);
  od.add(cia402::kStatusword, 0, T::kUnsigned16, A::kReadOnly, 0, "Statusword", true);
  od.add(kQuickStopOption, 0, T::kInteger16, A::kReadWrite, 2, "Quick stop option code");
  od.add(cia402::kModesOfOperation, 0, T::kInteger8, A::kReadWrite, 0, "Modes of operation", true);
  od.add(cia402::kModesDisplay, 0, T::kInteger8, A::kReadOnly, 0, "Modes of operation display",
         true);
  od.add(cia402::kPositionActual, 0, T::kInteger32, A::kReadOnly, 0, "Position actual value", true);
  od.add(cia402::kMaxTorque, 0, T::kUnsigned16, A::kReadWrite, 1000, "Max torque", true);
  od.add(cia402::kTargetPosition, 0, T::kInteger32, A::kReadWrite, 0, "Target position", true);
  od.add(cia402::kProfileVelocity, 0, T::kUnsigned32, A::kReadWrite, config.profile_velocity,
         "Profile velocity", true);
  od.add(kProfileAcceleration, 0, T::kUnsigned32, A::kReadWrite, 1'000'000, "Profile acceleration",
         true);
  od.add(kProfileDeceleration, 0, T::kUnsigned32, A::kReadWrite, 1'000'000, "Profile deceleration",
         true);
  od.add(kSupportedDriveModes, 0, T::kUnsigned32, A::kReadOnly, 0x0000'0001,
         "Supported drive modes");  // bit 0: pp
  // Defaults that are "base + node id" (CiA 306 writes them as $NODEID+base).
  for (const auto& [index, sub] : {std::pair<uint16_t, uint8_t>{kCobIdEmcy, 0},
                                   {0x1200, 1},
                                   {0x1200, 2},
                                   {0x1400, 1},
                                   {0x1800, 1}}) {
    od.find(index, sub)->node_relative = true;
  }
  return od;
}

void GripperNode::boot(TimePoint now) {
  od_.reset(0x1000, 0xFFFF);
  drive_error_ = 0;
  injected_error_ = 0;
  drive_.reset(config_.start_position);
  drive_.set_object_position(config_.object_position);
  reset_communication(now);
}

void GripperNode::reset_communication(TimePoint now) {
  od_.reset(0x1000, 0x1FFF);
  pdo_error_ = 0;  // communication errors belong to the communication state being reset
  od_.set(kErrorRegister, 0, error_register());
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
  if (cs == co::kSdoAbort) {  // the client gave up; nothing to answer
    segment_.active = false;
    return;
  }
  if ((cs & 0xE0) == 0x60) {  // upload segment request (ccs 3)
    upload_segment(req, resp);
    (void)tx_.send(resp);
    return;
  }
  segment_.active = false;  // any other request ends a segmented upload in progress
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
    const OdEntry* e = od_.find(index, sub);
    if (e != nullptr && e->type == DataType::kVisibleString && e->text.size() > 4) {
      // Segmented upload (CiA 301 §7.2.4.3.5): initiate response with the size indicated.
      resp.data[0] = 0x41;
      co::put_u32(resp.data, 4, static_cast<uint32_t>(e->text.size()));
      segment_ = {true, index, sub, e->text, 0, false};
    } else {
      uint32_t value = 0;
      uint8_t size = 0;
      abort = read(index, sub, value, size);
      if (abort == 0) {
        resp.data[0] = static_cast<uint8_t>(co::kSdoUploadExpedited | ((4 - size) << 2));
        co::put_u32(resp.data, 4, value);
      }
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
  if (e->type == DataType::kVisibleString) {  // 1..4 characters: expedited
    if (e->text.empty()) return co::kAbortGeneral;
    value = 0;
    for (std::size_t i = 0; i < e->text.size(); ++i)
      value |= static_cast<uint32_t>(static_cast<uint8_t>(e->text[i])) << (8 * i);
    size = static_cast<uint8_t>(e->text.size());
    return 0;
  }
  value = e->value;
  size = e->size;
  return 0;
}

void GripperNode::upload_segment(const CanFrame& req, CanFrame& resp) {
  resp.data = {};
  const bool toggle = (req.data[0] & 0x10) != 0;
  uint32_t abort = 0;
  if (!segment_.active) {
    abort = co::kAbortCommand;
  } else if (toggle != segment_.toggle) {
    abort = co::kAbortToggle;
  }
  if (abort != 0) {
    resp.data[0] = co::kSdoAbort;
    co::put_u16(resp.data, 1, segment_.index);
    resp.data[3] = segment_.sub;
    co::put_u32(resp.data, 4, abort);
    segment_.active = false;
    return;
  }
  const std::size_t left = segment_.data.size() - segment_.pos;
  const std::size_t n = left < 7 ? left : 7;
  for (std::size_t i = 0; i < n; ++i)
    resp.data[1 + i] = static_cast<uint8_t>(segment_.data[segment_.pos + i]);
  segment_.pos += n;
  const bool last = segment_.pos == segment_.data.size();
  // scs 0, t = bit 4, n = unused bytes (bits 3..1), c = bit 0 (last segment).
  resp.data[0] = static_cast<uint8_t>((toggle ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0));
  segment_.toggle = !segment_.toggle;
  if (last) segment_.active = false;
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
  if ((is_pdo_comm(index) && sub == 1) || index == kCobIdEmcy) {
    const uint32_t current = od_.get(index, sub);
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
  // Option codes 0..2 end in Switch on disabled, which is what the model does (it stops at once,
  // so the ramps of 1 and 2 take no time); 3..8 (stay in Quick stop active) are not modelled.
  if (index == kQuickStopOption && static_cast<int16_t>(value) > 2) return co::kAbortValueRange;
  if (index == kQuickStopOption && static_cast<int16_t>(value) < 0) return co::kAbortValueRange;
  if (index == 0x1017 && !from_pdo) last_heartbeat_ = now;

  e->value = value;
  if (index == cia402::kControlword) {
    drive_.write_controlword(static_cast<uint16_t>(value),
                             static_cast<int32_t>(od_.get(cia402::kTargetPosition)));
  } else if (index == kInjectFault && value != 0) {
    drive_.inject_fault(static_cast<uint16_t>(value));
    drive_error_ = static_cast<uint16_t>(value);
    send_emcy(drive_error_, now);
  } else if (index == kInjectEmcy) {
    set_error(injected_error_, static_cast<uint16_t>(value), now);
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
  std::size_t bytes = 0;
  for (const auto& m : entries) bytes += m.bits / 8U;
  // A PDO of the wrong length is not applied at all (CiA 301 §7.2.2.2): shorter than mapped is
  // 0x8210, longer is 0x8220. The error stays active (0x1001 bit 4) until an RPDO of the right
  // length arrives; one EMCY per change, so a babbling master does not flood the bus.
  if (frame.len != bytes) {
    set_error(pdo_error_, frame.len < bytes ? kEmcyPdoLength : kEmcyPdoLengthExceeded, now);
    return;
  }
  set_error(pdo_error_, 0, now);
  std::vector<uint32_t> values(entries.size());
  (void)co::unpack_pdo(frame, entries, values);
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

uint8_t GripperNode::error_register() const {
  return static_cast<uint8_t>(register_bits(drive_error_) | register_bits(pdo_error_) |
                              register_bits(injected_error_));
}

void GripperNode::set_error(uint16_t& slot, uint16_t code, TimePoint now) {
  if (slot == code) return;
  slot = code;
  send_emcy(code, now);
}

void GripperNode::send_emcy(uint16_t code, TimePoint /*now*/) {
  // 0x0000 announces that an error was reset; its register shows the errors still active.
  const uint8_t reg = error_register();
  od_.set(kErrorRegister, 0, reg);
  const uint32_t cob = od_.get(kCobIdEmcy);
  if ((cob & co::kPdoCobIdInvalid) != 0) return;  // EMCY producer disabled (bit 31)
  co::Emergency e;
  e.error_code = code;
  e.error_register = reg;
  CanFrame frame = co::emcy_frame(config_.node_id, e);
  frame.id = cob & 0x7FF;
  (void)tx_.send(frame);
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
  if (drive_.take_fault_cleared()) set_error(drive_error_, co::kEmcyNoError, now);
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
