#pragma once
// The devices allowed to connect, even with a valid certificate (a lost robot's certificate can
// be revoked here without reissuing the CA).
#include <set>
#include <string>
#include <string_view>

namespace edgegrasp::server::net {

class Allowlist {
 public:
  Allowlist() = default;
  explicit Allowlist(std::set<std::string> ids) : ids_(std::move(ids)) {}

  // One device id per line; blank lines and '#' comments ignored. Throws std::runtime_error
  // naming the file and line for a missing file or a malformed id.
  static Allowlist load(const std::string& path);

  [[nodiscard]] bool allows(std::string_view id) const {
    return ids_.find(std::string(id)) != ids_.end();
  }
  [[nodiscard]] std::size_t size() const { return ids_.size(); }

 private:
  std::set<std::string> ids_;
};

}  // namespace edgegrasp::server::net
