#pragma once
// A LATENT FRAME of the shape the codec sends for a 320x240 image (16 x 30 x 40, scale 0.5),
// carrying `data`: the frame the parser's tests and its benchmark (bench/protocol) feed. Needs
// edgegrasp::protocol.

#include <cstdint>
#include <utility>
#include <vector>

#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::test_support {

inline protocol::Frame latent_frame(std::vector<std::uint8_t> data) {
  protocol::Frame f;
  f.scheme = protocol::Scheme::kLatent;
  f.channels = 16;
  f.height = 30;
  f.width = 40;
  f.image_height = 240;
  f.image_width = 320;
  f.scale = 0.5f;
  f.data = std::move(data);
  return f;
}

}  // namespace edgegrasp::test_support
