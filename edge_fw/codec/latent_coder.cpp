#include "edgegrasp/edge_fw/codec/latent_coder.hpp"

namespace edgegrasp::edge_fw::codec {

entropy::EncodeResult encode_latent(std::span<const std::int8_t> latent,
                                    const entropy::CodingTables& tables,
                                    std::span<std::uint8_t> out) noexcept {
  return entropy::rans_encode(latent, tables, out);
}

}  // namespace edgegrasp::edge_fw::codec
