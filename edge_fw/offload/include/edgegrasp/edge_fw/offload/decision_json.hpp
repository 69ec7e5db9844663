#pragma once
// A Decision as one JSON object on one line, for the app's per-frame log. Hand-written and
// deterministic: fixed key order, times in milliseconds with 3 decimals (µs), accuracy and θ with
// 4, bytes and bytes/s as integers (any magnitude ≥ 1e15 in scientific notation, so the length
// stays bounded); a non-finite number is written as null. Example (one option):
//
// {"seq":1,"option":0,"name":"latent2","scheme":"LATENT","current":0,"reason":"initial",
//  "probe":false,"link_up":true,"throughput_Bps":125000,"throughput_source":"prior",
//  "rtt_ms":20.000,"model":{"fitted":false,"overhead_ms":0.000,"transfer":1.0000,"rtt":1.0000,
//  "edge":1.0000,"server":1.0000},"options":[{"name":"latent2","scheme":"LATENT",
//  "eligible":true,"accuracy":0.9300,"bytes":1200,"edge_ms":37.000,"server_ms":25.000,
//  "predicted_ms":91.600,"transfer_ms":9.600}]}
#include <cstddef>
#include <span>
#include <string>

#include "edgegrasp/edge_fw/offload/decision.hpp"

namespace edgegrasp::edge_fw::offload {

/// Enough for any decision of kMaxOptions options with names of kMaxNameBytes (each byte
/// escaped as \u00XX at worst) and numbers in the selector's clamped ranges.
inline constexpr std::size_t kDecisionJsonMaxBytes = 8192;

/// Writes the object into out (no terminating NUL) and returns its full length; when that exceeds
/// out.size(), out holds only the first out.size() characters. Allocates nothing.
std::size_t write_decision_json(const Decision& decision, std::span<char> out);

/// The same as a string (allocates).
std::string decision_json(const Decision& decision);

}  // namespace edgegrasp::edge_fw::offload
