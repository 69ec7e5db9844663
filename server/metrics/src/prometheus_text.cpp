#include "edgegrasp/server/metrics/prometheus_text.hpp"

#include <fmt/format.h>

#include <cmath>

namespace edgegrasp::server::metrics {
namespace {

void write_histogram(std::string& out, const char* name, const char* help, const Histogram& h) {
  const auto s = h.snapshot();
  out += fmt::format("# HELP {} {}\n# TYPE {} histogram\n", name, help, name);
  for (std::size_t i = 0; i < s.upper_bounds.size(); ++i) {
    out += fmt::format("{}_bucket{{le=\"{}\"}} {}\n", name, s.upper_bounds[i], s.cumulative[i]);
  }
  out += fmt::format("{}_bucket{{le=\"+Inf\"}} {}\n", name, s.count);
  out += fmt::format("{}_sum {}\n{}_count {}\n", name, s.sum, name, s.count);
}

void write_device_counter(std::string& out, const char* name, const char* help,
                          const std::map<std::string, DeviceCounters>& devices,
                          std::uint64_t DeviceCounters::*field) {
  out += fmt::format("# HELP {} {}\n# TYPE {} counter\n", name, help, name);
  for (const auto& [device, counters] : devices) {
    out +=
        fmt::format("{}{{device=\"{}\"}} {}\n", name, escape_label_value(device), counters.*field);
  }
}

void write_counter(std::string& out, const char* name, const char* help, std::uint64_t value) {
  out += fmt::format("# HELP {} {}\n# TYPE {} counter\n{} {}\n", name, help, name, name, value);
}

}  // namespace

std::string escape_label_value(const std::string& value) {
  std::string out;
  out.reserve(value.size());
  for (const char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string render_prometheus(const ServerMetrics& m) {
  std::string out;
  out.reserve(8192);
  write_histogram(out, "edgegrasp_queue_seconds", "Time from frame receipt to inference start.",
                  m.queue_seconds);
  write_histogram(out, "edgegrasp_decode_seconds",
                  "Entropy decode plus learned decoder (or JPEG/RAW preparation) per frame.",
                  m.decode_seconds);
  write_histogram(out, "edgegrasp_detect_seconds",
                  "Detector graphs plus post-processing per frame.", m.detect_seconds);
  write_histogram(out, "edgegrasp_total_seconds", "Time from frame receipt to GRASPS queued.",
                  m.total_seconds);
  write_histogram(out, "edgegrasp_batch_size", "Frames per inference batch.", m.batch_size);

  const auto devices = m.devices();
  write_device_counter(out, "edgegrasp_frames_received_total", "FRAME messages received.", devices,
                       &DeviceCounters::frames_in);
  write_device_counter(out, "edgegrasp_frames_dropped_total",
                       "Frames superseded by a newer frame of the same device before inference.",
                       devices, &DeviceCounters::frames_dropped);
  write_device_counter(out, "edgegrasp_frames_expired_total",
                       "Frames that waited longer than the staleness deadline and were not run.",
                       devices, &DeviceCounters::frames_expired);
  write_device_counter(out, "edgegrasp_frames_failed_total", "Frames whose inference failed.",
                       devices, &DeviceCounters::frames_failed);
  write_device_counter(out, "edgegrasp_frames_answered_total", "GRASPS messages sent.", devices,
                       &DeviceCounters::frames_done);

  out += fmt::format(
      "# HELP edgegrasp_connections_open Connections currently open.\n"
      "# TYPE edgegrasp_connections_open gauge\nedgegrasp_connections_open {}\n",
      m.connections_open.load());
  out += fmt::format(
      "# HELP edgegrasp_connections_total Connections accepted.\n"
      "# TYPE edgegrasp_connections_total counter\nedgegrasp_connections_total {}\n",
      m.connections_total.load());
  out += fmt::format(
      "# HELP edgegrasp_connections_refused_total Connections refused (limit, TLS, identity).\n"
      "# TYPE edgegrasp_connections_refused_total counter\n"
      "edgegrasp_connections_refused_total {}\n",
      m.connections_refused.load());
  write_counter(out, "edgegrasp_connections_evicted_total",
                "Pending connections closed to admit newer ones (pending budget).",
                m.connections_evicted.load());
  write_counter(out, "edgegrasp_connections_replaced_total",
                "Sessions closed for a newer session of the same device.",
                m.connections_replaced.load());
  write_counter(out, "edgegrasp_accept_errors_total",
                "Failed accepts on the robots' port (e.g. out of descriptors).",
                m.accept_errors.load());
  out += fmt::format(
      "# HELP edgegrasp_protocol_errors_total Sessions closed for a protocol error.\n"
      "# TYPE edgegrasp_protocol_errors_total counter\nedgegrasp_protocol_errors_total {}\n",
      m.protocol_errors.load());
  return out;
}

}  // namespace edgegrasp::server::metrics
