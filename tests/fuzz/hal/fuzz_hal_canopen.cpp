// Arbitrary frames and timing against the driver and the emulator on one in-memory bus: both must
// survive any traffic (no crash, no UB, bounded queues). Input: repeated records of
// [delay_ms:1][id_hi:1][id_lo:1][len:1][data:8].
#include <cstddef>
#include <cstdint>

#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace edgegrasp::hal;
  VirtualClock clock;
  sim::MemoryCanNetwork net(clock);
  auto master_port = net.attach(64);
  auto node_port = net.attach(64);
  auto attacker = net.attach(1);
  emulator::GripperNode node(*node_port, emulator::NodeConfig{});
  canopen::GripperDriver driver(*master_port, clock, canopen::GripperConfig{});
  node.boot(clock.now());
  driver.start();
  for (std::size_t at = 0; at + 12 <= size; at += 12) {
    clock.advance(std::chrono::milliseconds(data[at]));
    CanFrame f;
    f.id = (static_cast<uint32_t>(data[at + 1] & 0x07) << 8) | data[at + 2];
    f.len = static_cast<uint8_t>(data[at + 3] % 9);
    for (std::size_t i = 0; i < 8; ++i) f.data[i] = data[at + 4 + i];
    attacker->send(f);
    node.step(clock.now());
    driver.poll(clock.now());
    if ((data[at + 3] & 0x80) != 0) driver.open(0.04, clock.now());
    if ((data[at + 3] & 0x40) != 0) driver.reset_fault();
    if ((data[at + 3] & 0x20) != 0) driver.close(30.0, clock.now());
  }
  return 0;
}
