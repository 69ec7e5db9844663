// Reads the golden frames of tests/data/protocol (whitespace-separated hex bytes).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace edgegrasp::protocol::testing {

// Throws std::runtime_error when the file is missing or holds a non-hex token.
std::vector<std::uint8_t> read_hex_file(const std::string& path);

}  // namespace edgegrasp::protocol::testing
