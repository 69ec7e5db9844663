#include "ctl_session.hpp"

#include <cstdio>
#include <cstdlib>

namespace edgegrasp::hal::tools {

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

CtlSession::CtlSession(canopen::GripperDriver& driver, CanBus& injector, const Clock& clock,
                       CtlIo io)
    : driver_(driver), injector_(injector), clock_(clock), io_(std::move(io)), t0_(clock.now()) {}

double CtlSession::t() const {
  return std::chrono::duration<double>(clock_.now() - t0_).count();
}

void CtlSession::tick() {
  const auto before = driver_.state();
  const canopen::Error e = driver_.poll(clock_.now());
  const auto after = driver_.state();
  if (after.mode != before.mode || e != canopen::Error::kNone) report(e);
  io_.idle();
}

void CtlSession::report(canopen::Error e) {
  const auto s = driver_.state();
  const canopen::Error shown = e == canopen::Error::kNone ? driver_.last_error() : e;
  char line[256];
  std::snprintf(line, sizeof line,
                "ctl: t=%.3f mode=%s width=%.4f held=%d fault=%s code=0x%04X error=%s", t(),
                mode_name(s.mode), s.width_m, s.object_held ? 1 : 0, fault_name(s.fault),
                s.fault_code, std::string(canopen::to_string(shown)).c_str());
  std::string text = line;
  if (shown == driver_.last_error()) {
    const std::string detail = driver_.error_detail();
    if (!detail.empty()) text += " (" + detail + ")";
  }
  io_.print(text);
}

bool CtlSession::wait(const std::string& mode, double seconds) {
  const double end = t() + seconds;
  while (t() < end) {
    const GripperMode m = driver_.state().mode;
    if (mode == mode_name(m)) return true;
    if (m == GripperMode::kFault) return false;
    tick();
  }
  return mode == mode_name(driver_.state().mode);
}

bool CtlSession::run(const std::string& step) {
  const auto colon = step.find(':');
  const std::string verb = step.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : step.substr(colon + 1);
  char line[256];
  std::snprintf(line, sizeof line, "ctl: t=%.3f step %s", t(), step.c_str());
  io_.print(line);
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
    std::snprintf(line, sizeof line, "ctl: t=%.3f %s -> %s", t(), step.c_str(), result_name(r));
    io_.print(line);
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
  std::snprintf(line, sizeof line, "ctl: unknown step '%s'", step.c_str());
  io_.print(line);
  return false;
}

}  // namespace edgegrasp::hal::tools
