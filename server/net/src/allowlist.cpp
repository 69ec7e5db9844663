#include "edgegrasp/server/net/allowlist.hpp"

#include <fstream>
#include <stdexcept>

#include "edgegrasp/server/net/peer_identity.hpp"

namespace edgegrasp::server::net {

Allowlist Allowlist::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("allowlist '" + path + "': cannot open");
  std::set<std::string> ids;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    const std::string id = line.substr(first, last - first + 1);
    if (!valid_device_id(id)) {
      throw std::runtime_error("allowlist '" + path + "' line " + std::to_string(number) +
                               ": bad device id '" + id + "'");
    }
    ids.insert(id);
  }
  return Allowlist(std::move(ids));
}

}  // namespace edgegrasp::server::net
