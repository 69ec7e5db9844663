#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "edgegrasp/entropy/error.hpp"

namespace edgegrasp::entropy {

// Constants of models/FORMAT.md section 3.
inline constexpr std::uint32_t kPrecisionBits = 16;
inline constexpr std::uint32_t kTotalFrequency = 1u << kPrecisionBits;  // 65 536
inline constexpr std::uint32_t kStateLow = 1u << 16;                    // L, also the initial state
inline constexpr std::uint32_t kNibbleBits = 4;
inline constexpr std::uint32_t kNibbleFrequency = kTotalFrequency >> kNibbleBits;  // 4096
inline constexpr std::size_t kMaxChannels = 1024;

// One channel's table as the model file stores it: values min_value … min_value + n - 1 are in
// range, freq has n + 1 entries and freq[n] is the escape.
struct ChannelTableView {
  std::int32_t min_value = 0;
  std::span<const std::uint16_t> freq;
};

struct TableStatus {
  Error error = Error::kOk;
  std::size_t channel = 0;  // the offending channel when error != kOk
};

// A validated set of per-channel tables. Built once (at model load); the coders only read it.
class CodingTables {
 public:
  // Validates every channel and, only if all are valid, replaces the contents of *this.
  [[nodiscard]] TableStatus assign(std::span<const ChannelTableView> channels);

  [[nodiscard]] std::size_t channels() const noexcept { return channels_.size(); }
  [[nodiscard]] bool empty() const noexcept { return channels_.empty(); }

  struct Channel {
    std::int32_t min_value;
    std::uint32_t n;       // in-range symbol count; index n is the escape
    std::uint32_t offset;  // of this channel's first entry in cum()/freq() (n + 2 cum entries)
  };
  [[nodiscard]] const Channel& channel(std::size_t c) const noexcept { return channels_[c]; }
  // cum has n + 2 entries per channel (cum[n + 1] = 65 536); freq has n + 2 too (last unused).
  [[nodiscard]] std::span<const std::uint32_t> cum() const noexcept { return cum_; }
  [[nodiscard]] std::span<const std::uint32_t> freq() const noexcept { return freq_; }

 private:
  std::vector<Channel> channels_;
  std::vector<std::uint32_t> cum_;
  std::vector<std::uint32_t> freq_;
};

// Checks one channel table against section 3 (n ≥ 1, range, sizes, f ≥ 1, Σf = 65 536).
[[nodiscard]] Error validate_channel_table(const ChannelTableView& table) noexcept;

}  // namespace edgegrasp::entropy
