#pragma once
// The TLS 1.3 context of the robots' port. Both sides authenticate: the server presents its
// certificate and requires a client certificate chaining to the deployment CA (mutual TLS).
// The robot's side is edgegrasp::link::make_client_tls_context.
#include <boost/asio/ssl/context.hpp>
#include <string>

namespace edgegrasp::server::net {

struct TlsFiles {
  std::string ca_file;    // the deployment CA (PEM) that signs device certificates
  std::string cert_file;  // own certificate chain (PEM)
  std::string key_file;   // own private key (PEM)
  // Empty: none. Else every session's secrets are appended here for Wireshark (debugging only:
  // whoever has the file reads every robot's traffic; edgegrasp/tls/keylog.hpp).
  std::string keylog_file;
};

// TLS 1.3 only (min = max = 1.3), verify_peer + fail_if_no_peer_cert. Throws
// std::runtime_error naming the file when one cannot be loaded or the key does not match.
[[nodiscard]] boost::asio::ssl::context make_server_tls_context(const TlsFiles& files);

}  // namespace edgegrasp::server::net
