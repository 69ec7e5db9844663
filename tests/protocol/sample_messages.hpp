// Messages shared by the protocol tests: the golden set (mirrors protocol/golden/make_golden.py)
// and a generator of random valid messages.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol::testing {

// (golden file stem, the envelope it encodes), in make_golden.py's order.
std::vector<std::pair<std::string, Envelope>> golden_messages();

// A random message that passes validate(), with the given seq.
Envelope random_message(std::mt19937& rng, std::uint32_t seq);

std::string golden_path(const std::string& stem);

}  // namespace edgegrasp::protocol::testing
