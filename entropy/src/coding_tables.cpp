#include "edgegrasp/entropy/coding_tables.hpp"

namespace edgegrasp::entropy {

Error validate_channel_table(const ChannelTableView& table) noexcept {
  if (table.min_value < -128 || table.min_value > 127) return Error::kTableRange;
  if (table.freq.size() < 2) return table.freq.empty() ? Error::kTableSize : Error::kTableEmpty;
  const std::size_t n = table.freq.size() - 1;
  if (static_cast<std::int64_t>(table.min_value) + static_cast<std::int64_t>(n) - 1 > 127) {
    return Error::kTableRange;
  }
  std::uint32_t sum = 0;  // ≤ 257 · 65 535 < 2^32
  for (const std::uint16_t f : table.freq) {
    if (f == 0) return Error::kTableZeroFrequency;
    sum += f;
  }
  if (sum != kTotalFrequency) return Error::kTableSum;
  return Error::kOk;
}

TableStatus CodingTables::assign(std::span<const ChannelTableView> channels) {
  if (channels.empty()) return {Error::kNoChannels, 0};
  if (channels.size() > kMaxChannels) return {Error::kTooManyChannels, 0};
  std::size_t entries = 0;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const Error e = validate_channel_table(channels[c]);
    if (e != Error::kOk) return {e, c};
    entries += channels[c].freq.size() + 1;
  }
  std::vector<Channel> new_channels;
  std::vector<std::uint32_t> new_cum;
  std::vector<std::uint32_t> new_freq;
  new_channels.reserve(channels.size());
  new_cum.reserve(entries);
  new_freq.reserve(entries);
  for (const ChannelTableView& t : channels) {
    const auto n = static_cast<std::uint32_t>(t.freq.size() - 1);
    new_channels.push_back({t.min_value, n, static_cast<std::uint32_t>(new_cum.size())});
    std::uint32_t cum = 0;
    for (const std::uint16_t f : t.freq) {
      new_cum.push_back(cum);
      new_freq.push_back(f);
      cum += f;
    }
    new_cum.push_back(cum);  // = 65 536, the sentinel the decoder's search relies on
    new_freq.push_back(0);
  }
  channels_ = std::move(new_channels);
  cum_ = std::move(new_cum);
  freq_ = std::move(new_freq);
  return {Error::kOk, 0};
}

}  // namespace edgegrasp::entropy
