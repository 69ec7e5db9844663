#pragma once
// Probes: now and then one frame goes on an option not in use, so its compute and size estimates
// (and, for a bigger option, the throughput, which small writes cannot measure) stay current.
//
// A non-current option is a candidate when it is eligible, was last used at least `period` ago
// and is predicted within max_ratio × the current option's latency (so a 230 kB RAW frame is not
// pushed down a 1 Mbit/s link just to learn it is still slow). The least recently used candidate
// goes first (never used counts as oldest), and probes are spaced by period / candidates, so each
// option is probed about once per period and the probes are spread evenly, never in a burst; and
// optionally at least min_frames_between frames separate two probes.
// A confirmation request (a probe's throughput sample looked like a level shift) is served on the
// next frame, before anything else: a real change is then confirmed within one frame, not one
// period. A probe never changes the current option.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "edgegrasp/edge_fw/offload/option.hpp"

namespace edgegrasp::edge_fw::offload {

struct ProbeConfig {
  Duration period = std::chrono::seconds(1);  ///< per non-current option; zero: no probes
  double max_ratio = 4.0;
  /// At least this many frames between two probes; 0: off. A cap on the probes' share when
  /// frames are slow (4: at most one in 5), at the price of slower discovery: off by default,
  /// since the 2 s target needs each candidate probed about once a second.
  std::uint32_t min_frames_between = 0;
};

class ProbeScheduler {
 public:
  explicit ProbeScheduler(const ProbeConfig& config = {}) : config_(config) {}

  /// The option to probe now, if any (does not record it). While the link is not quiet (an
  /// estimator holds a possible change) only a confirmation is served: a scheduled probe of a
  /// big option at that moment could be a 230 kB frame down a link that just collapsed.
  std::optional<std::size_t> pick(TimePoint now, std::size_t current,
                                  std::span<const double> predicted_s,
                                  std::span<const bool> eligible, bool link_quiet = true) const;

  /// Every frame: the option it went on, and whether it was a probe.
  void record(TimePoint now, std::size_t option, bool probe);

  /// Probe `option` again on the next frame (if it is then eligible and not current).
  void request_confirm(std::size_t option);

 private:
  ProbeConfig config_;
  std::array<TimePoint, kMaxOptions> last_used_{};
  std::array<bool, kMaxOptions> used_{};
  TimePoint last_probe_{};
  bool probed_ = false;
  std::uint32_t frames_since_probe_ = 0;
  std::optional<std::size_t> confirm_;
};

}  // namespace edgegrasp::edge_fw::offload
