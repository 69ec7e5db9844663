// PPM/PGM headers and pixels from untrusted files: never read out of bounds, never allocate from
// an unchecked header.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "edgegrasp/hal/sim/ppm_image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace edgegrasp::hal::sim;
  const std::span<const uint8_t> file(data, size);
  PpmHeader header;
  std::string error;
  if (!parse_ppm_header(file, header, error)) return 0;
  // parse_ppm_header guarantees the pixel data is present, so this size is bounded by the input.
  std::vector<uint8_t> rgb(std::size_t{header.width} * header.height * 3);
  if (!decode_ppm(file, header, rgb, error)) __builtin_trap();
  return 0;
}
