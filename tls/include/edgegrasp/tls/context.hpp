#pragma once
// A TLS 1.3-only OpenSSL context loaded from the deployment's PEM files, as both ends of the
// robots' connection need it. The caller adds its side's verification rules.
#include <boost/asio/ssl/context.hpp>
#include <string>

namespace edgegrasp::tls {

struct Identity {
  std::string ca_file;      // the deployment CA (PEM): the trust anchor for the peer
  std::string cert_file;    // own certificate chain (PEM)
  std::string key_file;     // own private key (PEM)
  std::string keylog_file;  // empty: none; else every session's secrets are appended (keylog.hpp)
};

// Pins min = max = TLS 1.3 (a 1.2 peer fails the handshake instead of negotiating down), turns
// compression off, loads the CA, the chain and the key and checks that they match, and enables
// the key log when asked. Throws std::runtime_error naming the file that cannot be used; `role`
// ("server", "device") goes into those messages.
[[nodiscard]] boost::asio::ssl::context make_context(boost::asio::ssl::context::method method,
                                                     const Identity& identity,
                                                     const std::string& role);

}  // namespace edgegrasp::tls
