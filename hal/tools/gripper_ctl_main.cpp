// edgegrasp-gripper-ctl: drives a CANopen gripper through hal::canopen::GripperDriver and checks
// what happens, one step per argument; exits non-zero at the first step that fails.
//   edgegrasp-gripper-ctl --iface vcan0 up open:0.06 wait:idle expect-width:0.060 close:40
//       wait:holding expect-width:0.030 inject:60A#2B01200010230000 wait:fault
//       expect-fault:emergency
// Steps:
//   up                      bring-up (start) and wait until idle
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
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/linux/socketcan_bus.hpp"

namespace {

using namespace edgegrasp::hal;

const char* mode_name(GripperMode m) {
  switch (m) {
    case GripperMode::kOffline:
      return "offline";
    case GripperMode::kStarting:
      return "starting";
    case GripperMode::kIdle:
      return "idle";
    case GripperMode::kMoving:
      return "moving";
    case GripperMode::kHolding:
      return "holding";
    case GripperMode::kFault:
      return "fault";
  }
  return "?";
}

const char* fault_name(GripperFault f) {
  switch (f) {
    case GripperFault::kNone:
      return "none";
    case GripperFault::kDrive:
      return "drive";
    case GripperFault::kEmergency:
      return "emergency";
    case GripperFault::kCommunicationLost:
      return "communication-lost";
    case GripperFault::kTimeout:
      return "timeout";
    case GripperFault::kMotionTimeout:
      return "motion-timeout";
    case GripperFault::kConfiguration:
      return "configuration";
  }
  return "?";
}

const char* result_name(GripperResult r) {
  switch (r) {
    case GripperResult::kAccepted:
      return "accepted";
    case GripperResult::kStale:
      return "stale";
    case GripperResult::kNotReady:
      return "not-ready";
    case GripperResult::kBusy:
      return "busy";
    case GripperResult::kInvalidArgument:
      return "invalid-argument";
  }
  return "?";
}

class Session {
 public:
  Session(canopen::GripperDriver& driver, CanBus& injector, const Clock& clock)
      : driver_(driver), injector_(injector), clock_(clock), t0_(clock.now()) {}

  double t() const { return std::chrono::duration<double>(clock_.now() - t0_).count(); }

  /// One control-loop period: 5 ms, well under heartbeat_period / 2.
  void tick() {
    const auto before = driver_.state();
    const canopen::Error e = driver_.poll(clock_.now());
    const auto after = driver_.state();
    if (after.mode != before.mode || e != canopen::Error::kNone) report(e);
    struct timespec ts {
      0, 5'000'000
    };
    nanosleep(&ts, nullptr);
  }
  void report(canopen::Error e) {
    const auto s = driver_.state();
    std::printf(
        "ctl: t=%.3f mode=%s width=%.4f held=%d fault=%s code=0x%04X error=%s\n", t(),
        mode_name(s.mode), s.width_m, s.object_held ? 1 : 0, fault_name(s.fault), s.fault_code,
        std::string(canopen::to_string(e == canopen::Error::kNone ? driver_.last_error() : e))
            .c_str());
    std::fflush(stdout);
  }
  bool wait(const std::string& mode, double seconds) {
    const double end = t() + seconds;
    while (t() < end) {
      if (mode == mode_name(driver_.state().mode)) return true;
      tick();
    }
    return mode == mode_name(driver_.state().mode);
  }
  bool run(const std::string& step) {
    const auto colon = step.find(':');
    const std::string verb = step.substr(0, colon);
    const std::string arg = colon == std::string::npos ? "" : step.substr(colon + 1);
    std::printf("ctl: t=%.3f step %s\n", t(), step.c_str());
    std::fflush(stdout);
    if (verb == "start") return driver_.start() == canopen::Error::kNone;
    if (verb == "up") {
      if (driver_.start() != canopen::Error::kNone) return false;
      return wait("idle", 5.0);
    }
    if (verb == "open" || verb == "close" || verb == "stale-open") {
      const double v = std::atof(arg.c_str());
      const TimePoint observed =
          verb == "stale-open" ? clock_.now() - std::chrono::seconds(1) : clock_.now();
      const GripperResult r =
          verb == "close" ? driver_.close(v, observed) : driver_.open(v, observed);
      std::printf("ctl: t=%.3f %s -> %s\n", t(), step.c_str(), result_name(r));
      return verb == "stale-open" ? r == GripperResult::kStale : r == GripperResult::kAccepted;
    }
    if (verb == "stop") return driver_.stop() == GripperResult::kAccepted;
    if (verb == "reset")
      return driver_.reset_fault() == GripperResult::kAccepted && wait("idle", 5.0);
    if (verb == "wait") {
      const auto c2 = arg.find(':');
      const double secs = c2 == std::string::npos ? 5.0 : std::atof(arg.substr(c2 + 1).c_str());
      return wait(arg.substr(0, c2), secs);
    }
    if (verb == "expect-width") {
      const double w = driver_.state().width_m;
      const double want = std::atof(arg.c_str());
      return w > want - 0.0005 && w < want + 0.0005;
    }
    if (verb == "expect-fault") return arg == fault_name(driver_.state().fault);
    if (verb == "expect-error") return arg == canopen::to_string(driver_.last_error());
    if (verb == "inject") {
      const auto frame = parse_can_frame(arg);
      return frame && injector_.send(*frame) == CanResult::kOk;
    }
    if (verb == "sleep") {
      const double end = t() + std::atof(arg.c_str());
      while (t() < end) tick();
      return true;
    }
    std::fprintf(stderr, "ctl: unknown step '%s'\n", step.c_str());
    return false;
  }

 private:
  canopen::GripperDriver& driver_;
  CanBus& injector_;
  const Clock& clock_;
  TimePoint t0_;
};

}  // namespace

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
  bus->set_error_frames(true);
  canopen::GripperConfig config;
  config.node_id = static_cast<uint8_t>(node_id);
  config.heartbeat_period = std::chrono::milliseconds(heartbeat_ms);
  SteadyClock clock;
  canopen::GripperDriver driver(*bus, clock, config);
  Session session(driver, *injector, clock);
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
