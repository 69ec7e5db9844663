#pragma once
// The identity a device certificate proves. Decision (documented in server/README.md): the
// identity is the subject's commonName, which must occur exactly once and hold only the
// characters a HELLO device id may hold ([A-Za-z0-9._-], 1..64). SAN entries are not used for
// devices: make-certs.sh issues device certificates with CN = device id and no SAN, and one rule
// is easier to audit than a "CN or SAN" search that two parsers might read differently.
#include <openssl/ssl.h>

#include <optional>
#include <string>

namespace edgegrasp::server::net {

// The verified peer's identity, or nullopt when there is no peer certificate or its CN breaks
// the rule above.
[[nodiscard]] std::optional<std::string> peer_identity(const SSL* ssl);
[[nodiscard]] std::optional<std::string> certificate_identity(const X509* cert);

// True for a well-formed device id ([A-Za-z0-9._-], 1..64 characters).
[[nodiscard]] bool valid_device_id(std::string_view id);

}  // namespace edgegrasp::server::net
