#pragma once
// What the robot can do with a frame: the configured options among which AUTO picks, and the time
// types every call of this library uses (the caller owns the clock; nothing here reads it).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace edgegrasp::edge_fw::offload {

/// Monotonic time, the caller's. Same type as `edgegrasp::hal::TimePoint` (nanoseconds on
/// steady_clock), without depending on hal.
using TimePoint = std::chrono::steady_clock::time_point;
using Duration = std::chrono::nanoseconds;

/// How a frame reaches a grasp. The network schemes match protocol/SPEC.md's FRAME `scheme`.
enum class Scheme : std::uint8_t {
  kLatent = 1,  ///< int8 learned encoder + rANS; one option per shipped codec operating point
  kJpeg = 2,    ///< JPEG at one quality
  kRaw = 3,     ///< uncompressed RGB
  kLocal = 4,   ///< the detector on the device; no bytes leave
};

/// "LATENT", "JPEG", "RAW", "LOCAL".
std::string_view to_string(Scheme scheme);

/// True for every scheme that sends the frame to the server.
constexpr bool uses_network(Scheme scheme) {
  return scheme != Scheme::kLocal;
}

/// At most this many options: the decision carries per-option fields in fixed arrays, so no
/// decision allocates (4 codec points + a few JPEG qualities + RAW + LOCAL fit with room).
inline constexpr std::size_t kMaxOptions = 16;
/// Longest option name in bytes (JSON logs stay bounded).
inline constexpr std::size_t kMaxNameBytes = 32;

/// One option as the caller configures it. Options the build or the board lacks (no LOCAL
/// detector, no JPEG encoder) are simply not configured. The nominal figures are the priors the
/// estimators start from until the option's first measured frame.
struct OptionSpec {
  std::string name;  ///< for logs, e.g. "latent2", "jpeg75"; 1..kMaxNameBytes bytes
  Scheme scheme = Scheme::kLatent;
  double accuracy = 0.0;              ///< measured grasp accuracy, fraction in [0, 1] (model cards)
  double nominal_bytes = 0;           ///< typical payload bytes per frame (0 for LOCAL)
  Duration nominal_edge_compute{};    ///< encode / JPEG / local detect on this board
  Duration nominal_server_compute{};  ///< queue + decode + detect on the server (0 for LOCAL)
};

/// Seconds as a double (the estimators and the model work in seconds).
constexpr double seconds(Duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace edgegrasp::edge_fw::offload
