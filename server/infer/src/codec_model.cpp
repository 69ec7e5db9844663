#include "edgegrasp/server/infer/codec_model.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "edgegrasp/protocol/crc32c.hpp"

namespace edgegrasp::server::infer {
namespace {

constexpr std::uint8_t kMagic[8] = {'E', 'G', 'M', 'O', 'D', 'E', 'L', 0};
constexpr std::size_t kHeaderSize = 48;
constexpr std::size_t kMaxFile = 16u * 1024u * 1024u;

[[noreturn]] void refuse(const std::string& what) {
  throw std::runtime_error("model file: " + what);
}

struct Reader {
  std::span<const std::uint8_t> bytes;
  std::uint32_t u32(std::size_t at) const {
    if (at + 4 > bytes.size()) refuse("truncated at offset " + std::to_string(at));
    return static_cast<std::uint32_t>(bytes[at]) | static_cast<std::uint32_t>(bytes[at + 1]) << 8 |
           static_cast<std::uint32_t>(bytes[at + 2]) << 16 |
           static_cast<std::uint32_t>(bytes[at + 3]) << 24;
  }
  std::uint16_t u16(std::size_t at) const {
    if (at + 2 > bytes.size()) refuse("truncated at offset " + std::to_string(at));
    return static_cast<std::uint16_t>(bytes[at] | bytes[at + 1] << 8);
  }
};

}  // namespace

CodecModel parse_codec_model(std::span<const std::uint8_t> file) {
  if (looks_like_codec_bundle(file)) return parse_codec_bundle(file);
  const Reader r{file};
  if (file.size() < kHeaderSize) refuse("shorter than the 48-byte header");
  if (std::memcmp(file.data(), kMagic, sizeof kMagic) != 0)
    refuse("bad magic (neither EGMODEL nor EGCODEC)");
  if (r.u32(8) != 1) refuse("format_version " + std::to_string(r.u32(8)) + " (only 1 known)");
  if (r.u32(12) != kHeaderSize) refuse("header_size is not 48");
  const std::uint32_t total = r.u32(16);
  if (total != file.size() || total % 4 != 0 || total > kMaxFile) {
    refuse("total_size " + std::to_string(total) + " disagrees with the file's " +
           std::to_string(file.size()) + " bytes");
  }
  if (protocol::crc32c(file.subspan(24)) != r.u32(20)) refuse("CRC32C mismatch");

  CodecModel m;
  for (std::size_t i = 0; i < 8; ++i) m.model_id |= std::uint64_t{file[24 + i]} << (8 * i);
  m.downsample = r.u16(38);
  m.pad_rule = file[40];
  const std::size_t op_count = file[41];
  m.latent_channels = r.u16(44);
  if (m.downsample < 1 || m.downsample > 64) refuse("downsample out of 1..64");
  if (m.latent_channels < 1 || m.latent_channels > 1024) refuse("latent_channels out of 1..1024");
  if (op_count < 1 || op_count > 64) refuse("op_count out of 1..64");

  // Walk TNSR, the op sections and ENTR by their sizes (the CRC already vouches for the bytes).
  std::size_t at = kHeaderSize;
  for (std::size_t section = 0; section < op_count + 1; ++section) {
    const std::uint32_t size = r.u32(at + 4);
    if (size % 4 != 0 || at + 8 + size > total)
      refuse("section " + std::to_string(section) + " overruns the file");
    at += 8 + size;
  }
  if (at + 8 > total || std::memcmp(file.data() + at, "ENTR", 4) != 0)
    refuse("ENTR section not where §4 puts it");
  const std::uint32_t entr_size = r.u32(at + 4);
  const std::size_t entr_begin = at + 8;
  if (entr_begin + entr_size != total) refuse("bytes after the ENTR section");

  std::vector<std::vector<std::uint16_t>> freqs(m.latent_channels);
  std::vector<entropy::ChannelTableView> views(m.latent_channels);
  at = entr_begin;
  for (std::size_t c = 0; c < m.latent_channels; ++c) {
    const auto min_c = static_cast<std::int32_t>(r.u32(at));
    const std::uint32_t n = r.u32(at + 4);
    if (n < 1 || n > 256) refuse("channel " + std::to_string(c) + ": n_c out of range");
    auto& f = freqs[c];
    f.resize(n + 1);
    for (std::size_t i = 0; i <= n; ++i) f[i] = r.u16(at + 8 + 2 * i);
    at += 8 + ((2 * (n + 1) + 3) / 4) * 4;
    if (at > total) refuse("channel " + std::to_string(c) + " overruns ENTR");
    views[c] = {min_c, f};
  }
  if (at != total) refuse("ENTR size disagrees with its tables");
  const auto status = m.tables.assign(views);
  if (status.error != entropy::Error::kOk) {
    refuse("channel " + std::to_string(status.channel) + ": " +
           std::string(entropy::to_string(status.error)));
  }
  return m;
}

CodecModel load_codec_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("model file '" + path + "': cannot open");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (bytes.size() > kMaxFile) throw std::runtime_error("model file '" + path + "': over 16 MiB");
  // Either kind: a v1 model file (.egm) or a v2 codec bundle (.egc), told apart by the magic.
  try {
    return parse_codec_model(bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace edgegrasp::server::infer
