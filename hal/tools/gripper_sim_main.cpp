// edgegrasp-gripper-sim: the CANopen CiA 402 gripper emulator on a SocketCAN interface.
//   edgegrasp-gripper-sim --iface vcan0 --node 10 --object-mm 30
// Timed fault injection for scripted tests; the same faults can be injected at run time through
// the manufacturer objects 0x2001..0x2005 (see gripper_node.hpp), e.g. with cansend.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>

#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/linux/socketcan_bus.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) {
  g_stop = true;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace edgegrasp::hal;
  CLI::App app{"CANopen CiA 402 gripper emulator (a slave node on a SocketCAN interface)"};
  std::string iface;
  int node_id = 10;
  double start_mm = 10.0;
  double object_mm = 0.0;
  double max_mm = 100.0;
  double counts_per_mm = 1000.0;
  double speed_mm_s = 50.0;
  int heartbeat_ms = 0;
  double run_for_s = 0.0;
  double hb_stop_after_s = -1.0;
  double fault_after_s = -1.0;
  unsigned fault_code = 0x2310;
  unsigned sdo_abort_index = 0;
  app.add_option("--iface", iface, "CAN interface (vcan0, can0)")->required();
  app.add_option("--node", node_id, "CANopen node id")->check(CLI::Range(1, 127));
  app.add_option("--start-mm", start_mm, "jaw opening at power-on");
  app.add_option("--object-mm", object_mm, "width of the object between the jaws (0 = none)");
  app.add_option("--max-mm", max_mm, "mechanical opening limit");
  app.add_option("--counts-per-mm", counts_per_mm, "position units per millimetre");
  app.add_option("--speed-mm-s", speed_mm_s, "jaw speed before the master writes 0x6081");
  app.add_option("--heartbeat-ms", heartbeat_ms, "0x1017 at power-on (0 = off)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--run-for", run_for_s, "exit after this many seconds (0 = until SIGTERM)");
  app.add_option("--stop-heartbeat-after", hb_stop_after_s,
                 "silence the heartbeat after S seconds");
  app.add_option("--drive-fault-after", fault_after_s, "drive fault after S seconds");
  app.add_option("--drive-fault-code", fault_code, "error code of the injected drive fault");
  app.add_option("--sdo-abort-index", sdo_abort_index, "abort every SDO access to this index");
  CLI11_PARSE(app, argc, argv);

  std::string error;
  auto bus = linuxhal::SocketCanBus::open(iface, error);
  if (!bus) {
    std::fprintf(stderr, "edgegrasp-gripper-sim: %s\n", error.c_str());
    return 2;
  }
  const auto mm = [&](double v) { return static_cast<int32_t>(v * counts_per_mm); };
  emulator::NodeConfig config;
  config.node_id = static_cast<uint8_t>(node_id);
  config.limits = {0, mm(max_mm)};
  config.start_position = mm(start_mm);
  config.object_position = mm(object_mm);
  config.profile_velocity = static_cast<uint32_t>(mm(speed_mm_s));
  config.heartbeat_ms = static_cast<uint16_t>(heartbeat_ms);
  emulator::GripperNode node(*bus, config);

  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  SteadyClock clock;
  const TimePoint t0 = clock.now();
  node.boot(t0);
  if (sdo_abort_index != 0) node.local_write(0x2004, 0, sdo_abort_index, t0);
  std::printf("gripper-sim: node %d on %s, object %.1f mm\n", node_id, iface.c_str(), object_mm);
  std::fflush(stdout);
  const auto after = [&](double s) {
    return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
  };
  bool hb_stopped = false;
  bool faulted = false;
  while (!g_stop) {
    bus->wait_readable(std::chrono::milliseconds(1));
    const TimePoint now = clock.now();
    if (run_for_s > 0 && now - t0 >= after(run_for_s)) break;
    if (!hb_stopped && hb_stop_after_s >= 0 && now - t0 >= after(hb_stop_after_s)) {
      node.local_write(0x2002, 0, 1, now);
      hb_stopped = true;
      std::printf("gripper-sim: heartbeat stopped\n");
      std::fflush(stdout);
    }
    if (!faulted && fault_after_s >= 0 && now - t0 >= after(fault_after_s)) {
      node.local_write(0x2001, 0, fault_code, now);
      faulted = true;
      std::printf("gripper-sim: drive fault 0x%04X injected\n", fault_code);
      std::fflush(stdout);
    }
    node.step(now);
  }
  const CanCounters c = bus->counters();
  std::printf(
      "gripper-sim: exit; tx %llu (confirmed %llu, retries %llu) rx %llu dropped %llu sdo %llu\n",
      static_cast<unsigned long long>(c.tx_frames), static_cast<unsigned long long>(c.tx_confirmed),
      static_cast<unsigned long long>(c.tx_retry), static_cast<unsigned long long>(c.rx_frames),
      static_cast<unsigned long long>(c.rx_dropped),
      static_cast<unsigned long long>(node.sdo_requests()));
  return 0;
}
