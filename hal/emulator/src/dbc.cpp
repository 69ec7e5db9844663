#include "edgegrasp/hal/emulator/dbc.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "edgegrasp/hal/canopen/emcy.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/emulator/pdo_layout.hpp"

namespace edgegrasp::hal::emulator {
namespace {

namespace co = canopen;
namespace cia402 = canopen::cia402;

constexpr const char* kMaster = "Master";
constexpr const char* kGripper = "Gripper";

/// Shortest text that reads back as the same double ("0.001", "-2147483.648", "1").
std::string num(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

struct Signal {
  std::string name;
  unsigned start = 0;
  unsigned bits = 0;
  bool is_signed = false;
  double scale = 1.0;
  double offset = 0.0;
  std::string unit;
  std::string comment;
  std::vector<std::pair<uint32_t, std::string>> values;  ///< VAL_ table
};

struct Message {
  uint32_t id = 0;
  std::string name;
  unsigned bytes = 0;
  const char* sender = kMaster;
  const char* receiver = kGripper;
  std::string comment;
  std::vector<Signal> signals;
};

std::vector<std::pair<uint32_t, std::string>> controlword_values() {
  return {
      {cia402::kCwDisableVoltage, "Disable voltage"},
      {cia402::kCwQuickStop, "Quick stop"},
      {cia402::kCwShutdown, "Shutdown"},
      {cia402::kCwSwitchOn, "Switch on"},
      {cia402::kCwEnableOperation, "Enable operation"},
      {cia402::kCwEnableOperation | cia402::kCwChangeImmediately,
       "Enable operation, change immediately"},
      {cia402::kCwEnableOperation | cia402::kCwNewSetpoint | cia402::kCwChangeImmediately,
       "New set-point, change immediately"},
      {cia402::kCwEnableOperation | cia402::kCwNewSetpoint, "New set-point"},
      {cia402::kCwEnableOperation | cia402::kCwHalt, "Halt"},
      {cia402::kCwFaultReset, "Fault reset"},
  };
}

std::vector<Message> messages(uint8_t node) {
  std::vector<Message> out;
  {
    Message m{co::kCobNmt, "NMT",    2,
              kMaster,     kGripper, "NMT module control (CiA 301), node id 0 = all nodes",
              {}};
    m.signals.push_back(
        {"NmtCommand",
         0,
         8,
         false,
         1,
         0,
         "",
         "",
         {{static_cast<uint32_t>(co::NmtCommand::kStart), "Start"},
          {static_cast<uint32_t>(co::NmtCommand::kStop), "Stop"},
          {static_cast<uint32_t>(co::NmtCommand::kEnterPreOperational), "Enter pre-operational"},
          {static_cast<uint32_t>(co::NmtCommand::kResetNode), "Reset node"},
          {static_cast<uint32_t>(co::NmtCommand::kResetCommunication), "Reset communication"}}});
    m.signals.push_back({"NmtNodeId", 8, 8, false, 1, 0, "", "addressed node, 0 = all", {}});
    out.push_back(std::move(m));
  }
  out.push_back({0x080, "SYNC", 0, kMaster, kGripper, "SYNC (CiA 301), no data", {}});
  {
    Message m{co::kCobEmcy + node,
              "EMCY",
              8,
              kGripper,
              kMaster,
              "Emergency (CiA 301): COB-ID 0x1014, sent once when an error appears, error code 0 "
              "when one clears",
              {}};
    m.signals.push_back({"EmcyErrorCode",
                         0,
                         16,
                         false,
                         1,
                         0,
                         "",
                         "CiA 301 / 402 error code",
                         {{co::kEmcyNoError, "Error reset or no error"},
                          {co::kEmcyGeneric, "Generic error"},
                          {co::kEmcyOverCurrent, "Continuous over-current"},
                          {co::kEmcyOverTemperature, "Over-temperature"},
                          {0x8210, "PDO not processed due to length error"},
                          {0x8220, "PDO length exceeded"},
                          {co::kEmcyFollowingError, "Following error"}}});
    m.signals.push_back({"EmcyErrorRegister",
                         16,
                         8,
                         false,
                         1,
                         0,
                         "",
                         "0x1001: bit 0 generic, bit 4 communication",
                         {}});
    m.signals.push_back(
        {"EmcyManufacturer", 24, 40, false, 1, 0, "", "manufacturer-specific bytes", {}});
    out.push_back(std::move(m));
  }
  for (const PdoLayout& pdo : kGripperPdos) {
    const bool rx = pdo.direction == co::PdoDirection::kReceive;
    Message m{pdo.cob_id(node),
              pdo.name,
              pdo.bytes(),
              rx ? kMaster : kGripper,
              rx ? kGripper : kMaster,
              std::string(rx ? "RPDO" : "TPDO") + std::to_string(pdo.number) +
                  " as hal::canopen::GripperDriver maps it (event driven, type 255)",
              {}};
    unsigned at = 0;
    for (const PdoSignal& s : pdo.signals) {
      Signal sig{s.name, at, s.bits, s.is_signed, s.scale, s.offset, s.unit, s.comment, {}};
      if (s.index == cia402::kControlword && s.sub == 0) sig.values = controlword_values();
      m.signals.push_back(std::move(sig));
      at += s.bits;
    }
    out.push_back(std::move(m));
  }
  {
    Message m{co::kCobHeartbeat + node,
              "Heartbeat",
              1,
              kGripper,
              kMaster,
              "Heartbeat / boot-up (CiA 301): the node's NMT state, period 0x1017",
              {}};
    m.signals.push_back(
        {"NmtState",
         0,
         7,
         false,
         1,
         0,
         "",
         "",
         {{static_cast<uint32_t>(co::NmtState::kBootUp), "Boot-up"},
          {static_cast<uint32_t>(co::NmtState::kStopped), "Stopped"},
          {static_cast<uint32_t>(co::NmtState::kOperational), "Operational"},
          {static_cast<uint32_t>(co::NmtState::kPreOperational), "Pre-operational"}}});
    out.push_back(std::move(m));
  }
  return out;
}

std::pair<double, double> range(const Signal& s) {
  double lo = 0;
  double hi = 0;
  if (s.is_signed) {
    lo = -std::ldexp(1.0, static_cast<int>(s.bits) - 1);
    hi = std::ldexp(1.0, static_cast<int>(s.bits) - 1) - 1;
  } else {
    hi = std::ldexp(1.0, static_cast<int>(s.bits)) - 1;
  }
  return {lo * s.scale + s.offset, hi * s.scale + s.offset};
}

}  // namespace

std::string make_dbc(uint8_t node_id) {
  const std::vector<Message> msgs = messages(node_id);
  std::string out;
  out += "VERSION \"\"\n\n";
  out += "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\n";
  out += "BS_:\n\n";
  out += std::string("BU_: ") + kMaster + " " + kGripper + "\n\n";
  for (const Message& m : msgs) {
    out += "BO_ " + std::to_string(m.id) + " " + m.name + ": " + std::to_string(m.bytes) + " " +
           m.sender + "\n";
    for (const Signal& s : m.signals) {
      const auto [lo, hi] = range(s);
      out += " SG_ " + s.name + " : " + std::to_string(s.start) + "|" + std::to_string(s.bits) +
             "@1" + (s.is_signed ? "-" : "+") + " (" + num(s.scale) + "," + num(s.offset) + ") [" +
             num(lo) + "|" + num(hi) + "] \"" + s.unit + "\" " + m.receiver + "\n";
    }
    out += "\n";
  }
  out +=
      "CM_ \"edgegrasp CiA 402 gripper, generated by edgegrasp-gripper-eds --dbc from "
      "hal/emulator pdo_layout.hpp; do not edit\";\n";
  out += std::string("CM_ BU_ ") + kMaster + " \"CANopen master (hal::canopen::GripperDriver)\";\n";
  out += std::string("CM_ BU_ ") + kGripper + " \"CiA 402 gripper node (or the emulator)\";\n";
  for (const Message& m : msgs) {
    if (!m.comment.empty()) out += "CM_ BO_ " + std::to_string(m.id) + " \"" + m.comment + "\";\n";
    for (const Signal& s : m.signals)
      if (!s.comment.empty())
        out += "CM_ SG_ " + std::to_string(m.id) + " " + s.name + " \"" + s.comment + "\";\n";
  }
  out += "\n";
  for (const Message& m : msgs) {
    for (const Signal& s : m.signals) {
      if (s.values.empty()) continue;
      out += "VAL_ " + std::to_string(m.id) + " " + s.name;
      // Appended piece by piece: GCC 12 at -O3 on armv7 reports a false -Wrestrict for
      // `" " + std::to_string(v)` (its insert-at-0 path).
      for (const auto& [v, text] : s.values) {
        out += ' ';
        out += std::to_string(v);
        out += " \"";
        out += text;
        out += '"';
      }
      out += " ;\n";
    }
  }
  return out;
}

std::string gripper_dbc() {
  return make_dbc(NodeConfig{}.node_id);
}

}  // namespace edgegrasp::hal::emulator
