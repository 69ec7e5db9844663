#include "hex.hpp"

#include <fstream>
#include <stdexcept>

namespace edgegrasp::protocol::testing {

std::vector<std::uint8_t> read_hex_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<std::uint8_t> out;
  std::string token;
  while (in >> token) {
    std::size_t used = 0;
    const unsigned long v = std::stoul(token, &used, 16);
    if (used != token.size() || token.size() != 2 || v > 0xFF) {
      throw std::runtime_error("bad hex token '" + token + "' in " + path);
    }
    out.push_back(static_cast<std::uint8_t>(v));
  }
  return out;
}

}  // namespace edgegrasp::protocol::testing
