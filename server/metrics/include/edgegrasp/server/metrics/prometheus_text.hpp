#pragma once
// Renders ServerMetrics in the Prometheus text exposition format 0.0.4.
#include <string>

#include "edgegrasp/server/metrics/server_metrics.hpp"

namespace edgegrasp::server::metrics {

[[nodiscard]] std::string render_prometheus(const ServerMetrics& metrics);

// Escapes a label value: backslash, double quote and newline (exposition format rules).
[[nodiscard]] std::string escape_label_value(const std::string& value);

}  // namespace edgegrasp::server::metrics
