#pragma once
// The step interpreter of edgegrasp-gripper-ctl (see gripper_ctl_main.cpp for the steps), apart
// from SocketCAN and real time so the tests run it on the in-memory bus in virtual time.
#include <functional>
#include <string>

#include "edgegrasp/hal/can_bus.hpp"
#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::tools {

struct CtlIo {
  /// One control-loop period passes: sleep 5 ms (the tool) or advance virtual time (tests).
  std::function<void()> idle;
  /// One output line, without the newline.
  std::function<void(const std::string&)> print;
};

class CtlSession {
 public:
  CtlSession(canopen::GripperDriver& driver, CanBus& injector, const Clock& clock, CtlIo io);

  /// Runs one step; false when it failed (the tool then stops with exit status 1).
  bool run(const std::string& step);
  /// Prints the driver's state, `e` (or its last error) and that error's detail.
  void report(canopen::Error e);
  /// Seconds since the session began.
  double t() const;

 private:
  void tick();
  /// Polls until the mode is `mode` (true) or `seconds` passed; a fault ends the wait at once
  /// unless the fault is what it waits for (the driver leaves fault only by start/reset).
  bool wait(const std::string& mode, double seconds);

  canopen::GripperDriver& driver_;
  CanBus& injector_;
  const Clock& clock_;
  CtlIo io_;
  TimePoint t0_;
};

const char* mode_name(GripperMode m);
const char* fault_name(GripperFault f);
const char* result_name(GripperResult r);

}  // namespace edgegrasp::hal::tools
