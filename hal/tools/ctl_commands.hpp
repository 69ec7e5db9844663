#pragma once
// The generic CANopen commands of edgegrasp-gripper-ctl, for any node (not only the gripper):
//   sdo read NODE INDEX:SUB [TYPE]        upload (expedited or segmented); TYPE u8|u16|u32|
//                                         i8|i16|i32|str
//   sdo write NODE INDEX:SUB TYPE VALUE   expedited download
//   nmt start|stop|preop|reset-node|reset-comm NODE   (NODE 0 = all nodes)
//   hb watch NODE [SECONDS]               print the node's heartbeats (0 s = until killed)
//   scan [MS]                             which node ids answer an SDO read of 0x1000
// NODE is decimal, INDEX and SUB hexadecimal (with or without 0x), VALUE decimal or 0x-hex. Every
// frame a command sends and the frames it takes as answers are printed in candump -L form
// ("(0.001000) vcan0 60A#4000100000000000", seconds since the command began), then one result line.
// Downloads are expedited only (1..4 bytes).
#include <functional>
#include <string>
#include <vector>

#include "edgegrasp/hal/can_bus.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::tools {

struct CommandIo {
  CanBus* bus = nullptr;
  const Clock* clock = nullptr;
  /// One poll period passes (1 ms sleep in the tool; virtual time in tests).
  std::function<void()> idle;
  std::function<void(const std::string&)> print;
  std::string iface = "can0";  ///< the interface name in candump lines
  Duration sdo_timeout = std::chrono::milliseconds(500);
};

/// True when args[0] is a generic command (sdo, nmt, hb, scan) rather than a gripper step.
bool is_command(const std::vector<std::string>& args);
/// Runs the command; exit status 0 = done, 1 = the node refused or did not answer, 2 = usage.
int run_command(const std::vector<std::string>& args, const CommandIo& io);

}  // namespace edgegrasp::hal::tools
