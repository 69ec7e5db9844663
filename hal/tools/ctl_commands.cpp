#include "ctl_commands.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/error.hpp"
#include "edgegrasp/hal/canopen/nmt.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/canopen/sdo_client.hpp"

namespace edgegrasp::hal::tools {
namespace {

namespace co = canopen;

struct Type {
  const char* name;
  uint8_t size;
  bool is_signed;
};
// "str" (VISIBLE_STRING) is for reads: size 0 = whatever length the node sends.
constexpr Type kTypes[] = {{"u8", 1, false}, {"u16", 2, false}, {"u32", 4, false}, {"i8", 1, true},
                           {"i16", 2, true}, {"i32", 4, true},  {"str", 0, false}};

std::optional<Type> parse_type(const std::string& s) {
  for (const Type& t : kTypes)
    if (s == t.name) return t;
  return std::nullopt;
}

// long long: 0xFFFFFFFF must fit where long is 32 bits (armhf).
std::optional<long long> parse_long(const std::string& s, int base) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, base);
  if (end == nullptr || *end != '\0') return std::nullopt;
  return v;
}

std::optional<uint8_t> parse_node(const std::string& s, bool allow_all) {
  const auto v = parse_long(s, 10);
  if (!v || *v < (allow_all ? 0 : 1) || *v > co::kMaxNodeId) return std::nullopt;
  return static_cast<uint8_t>(*v);
}

/// "0x1018:1", "1018:01" -> {0x1018, 1}.
std::optional<std::pair<uint16_t, uint8_t>> parse_address(const std::string& s) {
  const auto colon = s.find(':');
  const std::string index = s.substr(0, colon);
  const std::string sub = colon == std::string::npos ? "0" : s.substr(colon + 1);
  const auto i = parse_long(index, 16);
  const auto j = parse_long(sub, 16);
  if (!i || !j || *i < 0 || *i > 0xFFFF || *j < 0 || *j > 0xFF) return std::nullopt;
  return std::pair{static_cast<uint16_t>(*i), static_cast<uint8_t>(*j)};
}

[[gnu::format(printf, 1, 2)]] std::string fmt(const char* format, ...) {
  char b[256];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(b, sizeof b, format, ap);
  va_end(ap);
  return b;
}

/// Prints the frames the command sends and the ones it takes, candump -L style.
class Trace {
 public:
  explicit Trace(const CommandIo& io) : io_(io), t0_(io.clock->now()) {}
  void frame(const CanFrame& f) const {
    const double t = std::chrono::duration<double>(io_.clock->now() - t0_).count();
    io_.print(fmt("(%.6f) %s %s", t, io_.iface.c_str(), to_string(f).c_str()));
  }
  double elapsed() const { return std::chrono::duration<double>(io_.clock->now() - t0_).count(); }

 private:
  const CommandIo& io_;
  TimePoint t0_;
};

/// A CanBus that prints every frame sent through it.
class TracingBus final : public CanBus {
 public:
  TracingBus(CanBus& bus, const Trace& trace) : bus_(bus), trace_(trace) {}
  CanResult send(const CanFrame& frame) override {
    const CanResult r = bus_.send(frame);
    if (r == CanResult::kOk) trace_.frame(frame);
    return r;
  }
  CanResult receive(CanFrame& out) override { return bus_.receive(out); }
  CanResult set_filters(std::span<const CanFilter> f) override { return bus_.set_filters(f); }
  CanResult set_error_frames(bool on) override { return bus_.set_error_frames(on); }
  CanCounters counters() const override { return bus_.counters(); }

 private:
  CanBus& bus_;
  const Trace& trace_;
};

std::string describe_failure(const co::SdoClient& sdo) {
  if (sdo.error() == co::Error::kSdoAbort) {
    return fmt("aborted 0x%08X (%s) naming 0x%04X:%02X", sdo.abort_code(),
               std::string(co::sdo_abort_text(sdo.abort_code())).c_str(), sdo.abort_index(),
               sdo.abort_sub());
  }
  return std::string(co::to_string(sdo.error()));
}

/// Runs one SDO transfer to its end; frames that are not its answer are left unprinted.
void finish(co::SdoClient& sdo, co::Transmitter& tx, const Trace& trace, const CommandIo& io) {
  while (sdo.status() == co::SdoClient::Status::kBusy) {
    (void)tx.flush();
    CanFrame f;
    while (io.bus->receive(f) == CanResult::kOk) {
      if (sdo.on_frame(f)) trace.frame(f);
    }
    sdo.poll(io.clock->now());
    if (sdo.status() != co::SdoClient::Status::kBusy) break;
    io.idle();
  }
}

std::string show_value(uint32_t raw, uint8_t size, const std::optional<Type>& type) {
  const uint8_t n = type ? type->size : size;
  const uint32_t v = n >= 4 ? raw : raw & ((1U << (8U * n)) - 1U);
  if (type && type->is_signed) {
    const int64_t s = n == 1   ? static_cast<int8_t>(v)
                      : n == 2 ? static_cast<int16_t>(v)
                               : static_cast<int32_t>(v);
    return fmt("%lld (0x%0*X, %s)", static_cast<long long>(s), 2 * n, v, type->name);
  }
  return fmt("0x%0*X = %u (%s)", 2 * n, v, v, type ? type->name : fmt("%u bytes", n).c_str());
}

int sdo_command(const std::vector<std::string>& a, const CommandIo& io) {
  const bool read = a.size() >= 4 && a[1] == "read" && a.size() <= 5;
  const bool write = a.size() == 6 && a[1] == "write";
  if (!read && !write) return 2;
  const auto node = parse_node(a[2], false);
  const auto addr = parse_address(a[3]);
  const auto type = a.size() >= 5 ? parse_type(a[4]) : std::nullopt;
  if (!node || !addr || (a.size() >= 5 && !type)) return 2;
  Trace trace(io);
  TracingBus bus(*io.bus, trace);
  co::Transmitter tx(bus);
  co::SdoClient sdo(tx, *node, io.sdo_timeout);
  const auto [index, sub] = *addr;
  if (write) {
    const auto value = parse_long(a[5], 0);
    if (!value || type->size == 0) return 2;
    // The value must fit the type: no silent truncation of 300 to a u8's 44.
    const int bits = 8 * type->size;
    const long long lo = type->is_signed ? -(1LL << (bits - 1)) : 0;
    const long long hi = type->is_signed ? (1LL << (bits - 1)) - 1 : (1LL << bits) - 1;
    if (*value < lo || *value > hi) return 2;
    if (sdo.download(index, sub, static_cast<uint32_t>(*value), type->size, io.clock->now()) !=
        co::Error::kNone) {
      io.print("sdo: cannot send (bus error)");
      return 1;
    }
  } else if (sdo.upload_segmented(index, sub, io.clock->now()) != co::Error::kNone) {
    io.print("sdo: cannot send (bus error)");
    return 1;
  }
  finish(sdo, tx, trace, io);
  if (sdo.status() != co::SdoClient::Status::kDone) {
    io.print(fmt("sdo: node %u 0x%04X:%02X %s", *node, index, sub, describe_failure(sdo).c_str()));
    return 1;
  }
  if (write) {
    io.print(fmt("sdo: node %u 0x%04X:%02X written", *node, index, sub));
  } else if ((type && type->size == 0) || (!type && sdo.segmented())) {
    const auto d = sdo.data();
    io.print(fmt("sdo: node %u 0x%04X:%02X = \"%s\" (%zu bytes)", *node, index, sub,
                 std::string(d.begin(), d.end()).c_str(), d.size()));
  } else {
    io.print(fmt("sdo: node %u 0x%04X:%02X = %s", *node, index, sub,
                 show_value(sdo.value(), sdo.value_size(), type).c_str()));
  }
  return 0;
}

int nmt_command(const std::vector<std::string>& a, const CommandIo& io) {
  if (a.size() != 3) return 2;
  const auto node = parse_node(a[2], true);
  if (!node) return 2;
  co::NmtCommand cmd;
  if (a[1] == "start") {
    cmd = co::NmtCommand::kStart;
  } else if (a[1] == "stop") {
    cmd = co::NmtCommand::kStop;
  } else if (a[1] == "preop") {
    cmd = co::NmtCommand::kEnterPreOperational;
  } else if (a[1] == "reset-node") {
    cmd = co::NmtCommand::kResetNode;
  } else if (a[1] == "reset-comm") {
    cmd = co::NmtCommand::kResetCommunication;
  } else {
    return 2;
  }
  Trace trace(io);
  TracingBus bus(*io.bus, trace);
  if (bus.send(co::nmt_frame(cmd, *node)) != CanResult::kOk) {
    io.print("nmt: cannot send (bus error)");
    return 1;
  }
  io.print(fmt("nmt: %s sent to %s", a[1].c_str(),
               *node == 0 ? "all nodes" : fmt("node %u", *node).c_str()));
  return 0;
}

const char* state_name(co::NmtState s) {
  switch (s) {
    case co::NmtState::kBootUp:
      return "boot-up";
    case co::NmtState::kStopped:
      return "stopped";
    case co::NmtState::kOperational:
      return "operational";
    case co::NmtState::kPreOperational:
      return "pre-operational";
  }
  return "?";
}

int hb_command(const std::vector<std::string>& a, const CommandIo& io) {
  if ((a.size() != 3 && a.size() != 4) || a[1] != "watch") return 2;
  const auto node = parse_node(a[2], false);
  const double seconds = a.size() == 4 ? std::atof(a[3].c_str()) : 0.0;
  if (!node || seconds < 0) return 2;
  Trace trace(io);
  int seen = 0;
  while (seconds == 0.0 || trace.elapsed() < seconds) {
    CanFrame f;
    while (io.bus->receive(f) == CanResult::kOk) {
      if (const auto state = co::parse_heartbeat(f, *node)) {
        trace.frame(f);
        io.print(fmt("hb: node %u %s", *node, state_name(*state)));
        ++seen;
      }
    }
    io.idle();
  }
  io.print(fmt("hb: node %u: %d heartbeats in %.3f s", *node, seen, seconds));
  return seen > 0 ? 0 : 1;
}

int scan_command(const std::vector<std::string>& a, const CommandIo& io) {
  if (a.size() > 2) return 2;
  const auto ms = a.size() == 2 ? parse_long(a[1], 10) : std::optional<long long>(200);
  if (!ms || *ms <= 0) return 2;
  Trace trace(io);
  TracingBus bus(*io.bus, trace);
  co::Transmitter tx(bus, 256);
  // One request per node id at once: 127 sequential timeouts would take 127 x the timeout. Nodes
  // that do not answer are not sent an abort (there is nobody to tell).
  std::vector<std::unique_ptr<co::SdoClient>> clients;
  const Duration timeout = std::chrono::milliseconds(*ms);
  for (uint8_t n = 1; n <= co::kMaxNodeId; ++n) {
    clients.push_back(std::make_unique<co::SdoClient>(tx, n, timeout));
    (void)clients.back()->upload(co::cia402::kDeviceType, 0, io.clock->now());
  }
  const TimePoint end = io.clock->now() + timeout;
  auto busy = [&] {
    for (const auto& c : clients)
      if (c->status() == co::SdoClient::Status::kBusy) return true;
    return false;
  };
  while (io.clock->now() < end && busy()) {
    (void)tx.flush();
    CanFrame f;
    while (io.bus->receive(f) == CanResult::kOk) {
      for (const auto& c : clients) {
        if (c->status() == co::SdoClient::Status::kBusy && c->on_frame(f)) {
          trace.frame(f);
          break;
        }
      }
    }
    if (busy()) io.idle();
  }
  int found = 0;
  for (uint8_t n = 1; n <= co::kMaxNodeId; ++n) {
    const co::SdoClient& c = *clients[n - 1U];
    if (c.status() == co::SdoClient::Status::kDone) {
      io.print(
          fmt("scan: node %u device type 0x%08X (profile %u)", n, c.value(), c.value() & 0xFFFFU));
      ++found;
    } else if (c.status() == co::SdoClient::Status::kFailed) {
      io.print(fmt("scan: node %u answers, 0x1000 %s", n, describe_failure(c).c_str()));
      ++found;
    }
  }
  io.print(fmt("scan: %d node(s) answered within %lld ms", found, *ms));
  return found > 0 ? 0 : 1;
}

}  // namespace

bool is_command(const std::vector<std::string>& args) {
  return !args.empty() &&
         (args[0] == "sdo" || args[0] == "nmt" || args[0] == "hb" || args[0] == "scan");
}

int run_command(const std::vector<std::string>& args, const CommandIo& io) {
  int status = 2;
  if (args.empty()) {
    status = 2;
  } else if (args[0] == "sdo") {
    status = sdo_command(args, io);
  } else if (args[0] == "nmt") {
    status = nmt_command(args, io);
  } else if (args[0] == "hb") {
    status = hb_command(args, io);
  } else if (args[0] == "scan") {
    status = scan_command(args, io);
  }
  if (status == 2) io.print("usage: see the header of hal/tools/ctl_commands.hpp");
  return status;
}

}  // namespace edgegrasp::hal::tools
