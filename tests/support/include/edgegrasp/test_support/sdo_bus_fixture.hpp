#pragma once
// The fixtures of the CANopen tests (tests/hal/canopen). CanBusFixture: a master and a scripted
// node on the in-memory bus in virtual time (the gripper driver's test, which builds its own
// SDO client inside the driver). SdoBusFixture adds an SDO client for node 0x0A with a 100 ms
// timeout and the two steps the SDO-level tests script with: sent() (the next frame the master
// put on the bus, in candump form) and reply() (a frame from the node, fed to the client). Needs
// edgegrasp::hal_canopen and edgegrasp::hal_sim.

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>

#include "edgegrasp/hal/can_bus.hpp"
#include "edgegrasp/hal/can_frame.hpp"
#include "edgegrasp/hal/canopen/sdo_client.hpp"
#include "edgegrasp/hal/canopen/transmitter.hpp"
#include "edgegrasp/hal/clock.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace edgegrasp::test_support {

class CanBusFixture : public ::testing::Test {
 protected:
  hal::VirtualClock clock;
  hal::sim::MemoryCanNetwork net{clock};
  std::unique_ptr<hal::sim::MemoryCanPort> master = net.attach();
  std::unique_ptr<hal::sim::MemoryCanPort> node = net.attach();
};

class SdoBusFixture : public CanBusFixture {
 protected:
  hal::canopen::Transmitter tx{*master};
  hal::canopen::SdoClient sdo{tx, 0x0A, std::chrono::milliseconds{100}};

  // The next frame the master sent, in candump form; "<none>" when there is none.
  std::string sent() {
    hal::CanFrame f;
    if (node->receive(f) != hal::CanResult::kOk) return "<none>";
    return hal::to_string(f);
  }
  // The node sends `text` (candump form); every frame the master has is fed to the SDO client.
  void reply(const char* text) {
    ASSERT_EQ(node->send(*hal::parse_can_frame(text)), hal::CanResult::kOk);
    hal::CanFrame f;
    while (master->receive(f) == hal::CanResult::kOk) sdo.on_frame(f);
  }
};

}  // namespace edgegrasp::test_support
