// edgegrasp-gripper-ctl: drives a CANopen gripper through hal::canopen::GripperDriver and checks
// what happens, one step per argument; exits non-zero at the first step that fails.
//   edgegrasp-gripper-ctl --iface vcan0 up open:0.06 wait:idle expect-width:0.060 close:40
//       wait:holding expect-width:0.030 inject:60A#2B01200010230000 wait:fault
//       expect-fault:emergency
// Steps:
//   up                      bring-up (start) and wait until idle; fails at once on a fault
//   start                   bring-up without waiting (for bring-ups that must fail)
//   open:<m> close:<N>      commands built from a fresh observation (now)
//   stale-open:<m>          a command built from an observation 1 s old: must be refused
//   stop  reset             quick stop / fault reset (reset waits until idle again)
//   wait:<mode>[:<s>]       wait for idle|moving|holding|fault|starting (default 5 s)
//   expect-width:<m>        measured width within 0.5 mm
//   expect-fault:<kind>
//   none|drive|emergency|communication-lost|timeout|motion-timeout|configuration
//   expect-error:<name>     last driver error (canopen::to_string names, e.g. heartbeat-lost)
//   inject:<frame>          send a raw frame (cansend syntax) from a second socket
//   sleep:<s>               keep polling for s seconds
// Or one generic CANopen command for any node (ctl_commands.hpp), candump-style output:
//   edgegrasp-gripper-ctl --iface vcan0 sdo read 10 1018:1 u32
//   edgegrasp-gripper-ctl --iface vcan0 -- sdo write 10 607A:0 i32 -5000
//   edgegrasp-gripper-ctl --iface vcan0 nmt reset-node 10 | hb watch 10 3 | scan
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "ctl_commands.hpp"
#include "ctl_session.hpp"
#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/linux/socketcan_bus.hpp"

using namespace edgegrasp::hal;

int main(int argc, char** argv) {
  CLI::App app{"Drive a CANopen CiA 402 gripper step by step (HIL checks, bench use)"};
  std::string iface;
  int node_id = 10;
  int heartbeat_ms = 100;
  std::vector<std::string> steps;
  app.add_option("--iface", iface, "CAN interface")->required();
  app.add_option("--node", node_id, "CANopen node id")->check(CLI::Range(1, 127));
  app.add_option("--heartbeat-ms", heartbeat_ms, "heartbeat period to configure")
      ->check(CLI::Range(10, 10000));
  app.add_option("steps", steps, "steps to run in order")->required();
  CLI11_PARSE(app, argc, argv);

  std::string error;
  auto bus = linuxhal::SocketCanBus::open(iface, error);
  auto injector = bus ? linuxhal::SocketCanBus::open(iface, error) : nullptr;
  if (!bus || !injector) {
    std::fprintf(stderr, "edgegrasp-gripper-ctl: %s\n", error.c_str());
    return 2;
  }
  if (tools::is_command(steps)) {
    SteadyClock clock;
    tools::CommandIo io;
    io.bus = bus.get();
    io.clock = &clock;
    io.iface = iface;
    io.idle = [&bus] { bus->wait_readable(std::chrono::milliseconds(1)); };
    io.print = [](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    };
    return tools::run_command(steps, io);
  }
  bus->set_error_frames(true);
  canopen::GripperConfig config;
  config.node_id = static_cast<uint8_t>(node_id);
  config.heartbeat_period = std::chrono::milliseconds(heartbeat_ms);
  SteadyClock clock;
  canopen::GripperDriver driver(*bus, clock, config);
  tools::CtlIo io;
  io.idle = [] {
    // One control-loop period: 5 ms, well under heartbeat_period / 2.
    struct timespec ts {
      0, 5'000'000
    };
    nanosleep(&ts, nullptr);
  };
  io.print = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  tools::CtlSession session(driver, *injector, clock, io);
  for (const std::string& step : steps) {
    if (!session.run(step)) {
      session.report(canopen::Error::kNone);
      std::printf("ctl: FAILED at step %s\n", step.c_str());
      return 1;
    }
  }
  const CanCounters c = bus->counters();
  std::printf(
      "ctl: all %zu steps passed; tx %llu confirmed %llu retries %llu rx %llu dropped %llu\n",
      steps.size(), static_cast<unsigned long long>(c.tx_frames),
      static_cast<unsigned long long>(c.tx_confirmed), static_cast<unsigned long long>(c.tx_retry),
      static_cast<unsigned long long>(c.rx_frames), static_cast<unsigned long long>(c.rx_dropped));
  return 0;
}
