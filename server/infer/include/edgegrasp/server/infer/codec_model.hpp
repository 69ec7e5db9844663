#pragma once
// What the server needs of an edge model file (models/FORMAT.md §4): the model id, the latent
// shape rule and the entropy tables. The ops are the edge's business; the server checks the
// whole file's CRC and reads the header and the ENTR section only.
#include <cstdint>
#include <span>
#include <string>

#include "edgegrasp/entropy/coding_tables.hpp"

namespace edgegrasp::server::infer {

struct CodecModel {
  std::uint64_t model_id = 0;  // the 8 id bytes read little-endian, as HELLO carries it
  std::uint16_t downsample = 0;
  std::uint16_t latent_channels = 0;
  std::uint8_t pad_rule = 0;
  entropy::CodingTables tables;
};

// Throws std::runtime_error naming the field for anything §4 refuses that the server reads
// (magic, version, sizes, CRC, section walk, ENTR tables).
CodecModel parse_codec_model(std::span<const std::uint8_t> file);
CodecModel load_codec_model(const std::string& path);

}  // namespace edgegrasp::server::infer
